#include "core/vision/zone.h"

#include <fstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::vision {
namespace {

TEST(ZoneFile, RoundTripKeepsEveryNumber) {
  Zone z;
  z.name = "north";
  z.camera.model = geometry::LensModel::kFisheye;
  z.camera.width = 1920;
  z.camera.height = 1080;
  z.camera.fx = 700.123456789;
  z.camera.fy = 701.5;
  z.camera.cx = 960.25;
  z.camera.cy = 539.75;
  z.camera.distortion = {0.01, -0.002, 0.0003, -0.00004};
  z.polygon_from_camera.linear() = Eigen::AngleAxisd(2.9, Eigen::Vector3d(0.1, 1, 0.2).normalized()).toRotationMatrix();
  z.polygon_from_camera.translation() = Eigen::Vector3d(1.25, 2.5, 2.75);
  z.polygon_from_image = Eigen::Matrix3d::Identity() * 0.5;
  z.tags_used = {1, 4, 9};
  z.residual_px = 0.12;
  z.residual_mm = 0.34;
  const std::string path = testing::TempDir() + "zone.yaml";
  SaveZone(path, z);
  const Zone g = LoadZone(path);
  EXPECT_EQ(g.name, "north");
  EXPECT_EQ(g.camera.model, geometry::LensModel::kFisheye);
  EXPECT_DOUBLE_EQ(g.camera.fx, z.camera.fx);
  EXPECT_EQ(g.camera.distortion, z.camera.distortion);
  EXPECT_TRUE(g.polygon_from_camera.isApprox(z.polygon_from_camera, 1e-15));
  EXPECT_TRUE(g.polygon_from_image->isApprox(*z.polygon_from_image));
  EXPECT_EQ(g.tags_used, z.tags_used);
  EXPECT_EQ(g.calibration_id, CalibrationId(z));
  EXPECT_EQ(g.calibration_id.size(), 16u);
  EXPECT_EQ(g.camera.readout_time_s, 0);
  // A rolling shutter's readout time is kept and makes another calibration.
  z.camera.readout_time_s = 0.0312;
  SaveZone(path, z);
  const Zone r = LoadZone(path);
  EXPECT_DOUBLE_EQ(r.camera.readout_time_s, 0.0312);
  EXPECT_EQ(r.calibration_id, CalibrationId(z));
  EXPECT_NE(r.calibration_id, g.calibration_id);
}

TEST(ZoneFile, NotARotationIsNamed) {
  const std::string path = testing::TempDir() + "bad_zone.yaml";
  std::ofstream(path) << "camera: {model: pinhole, image_width: 640, image_height: 480, fx_fy_cx_cy: [500, 500, 320, 240]}\n"
                         "polygon_from_camera: {rotation: [1, 0, 0, 0, 2, 0, 0, 0, 1], translation: [0, 0, 2]}\n";
  try {
    LoadZone(path);
    FAIL();
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("polygon_from_camera.rotation[4]: expected a finite number in [-1.001, 1.001]"), std::string::npos) << e.what();
  }
}

// The attacks on zone files: each names the field and the range.
TEST(ZoneFile, StrictNumbersKeysAndACameraAboveTheFloor) {
  const std::string camera = "camera: {model: pinhole, image_width: 640, image_height: 480, fx_fy_cx_cy: [500, 500, 320, 240]}\n";
  const std::string pose = "polygon_from_camera: {rotation: [1, 0, 0, 0, -1, 0, 0, 0, -1], translation: [1, 1, 2]}\n";
  auto error = [](const std::string& text) {
    try {
      ParseZone(text, "z.yaml");
    } catch (const util::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(camera + pose), "");
  EXPECT_NE(error(camera + "polygon_from_camera: {rotation: [1, 0, 0, 0, -1, 0, 0, 0, -1], translation: [1, 1, -2]}\n")
                .find("z.yaml: polygon_from_camera.translation[2]: the camera must be above the floor"),
            std::string::npos);
  EXPECT_NE(error(camera + "polygon_from_camera: {rotation: [.nan, 0, 0, 0, -1, 0, 0, 0, -1], translation: [1, 1, 2]}\n")
                .find("polygon_from_camera.rotation[0]: expected a finite number"),
            std::string::npos);
  EXPECT_NE(error("camera: {model: pinhole, image_width: 640, image_height: 480, fx_fy_cx_cy: [.inf, 500, 320, 240]}\n" + pose)
                .find("camera.fx_fy_cx_cy[0]: expected a finite number"),
            std::string::npos);
  EXPECT_NE(error("camera: {model: pinhole, image_width: 640, image_height: 480, fx_fy_cx_cy: [1e300, 500, 320, 240]}\n" + pose)
                .find("camera: focal lengths fx, fy must be in (0, 1000000] px"),
            std::string::npos);
  EXPECT_NE(error("camera: {model: pinhole, image_width: 640, image_height: 480, fx_fy_cx_cy: [500, 500, 320, 240], "
                  "distortion: [0, .nan, 0, 0, 0]}\n" + pose)
                .find("camera.distortion[1]: expected a finite number"),
            std::string::npos);
  EXPECT_NE(error(camera + pose + "residual_pz: 1\n").find("residual_pz: unknown key, did you mean residual_px?"), std::string::npos);
  EXPECT_NE(error(camera + pose + "tags_used: [1, 99999]\n").find("tags_used[1]: expected a finite number in [0, 586]"), std::string::npos);
}

// The floor uncertainty keys: optional (0 = unknown, not written), kept exactly, outside the
// calibration id, and strict like the rest.
TEST(ZoneFile, FloorSigmaKeysRoundTripAndAreChecked) {
  const std::string camera = "camera: {model: pinhole, image_width: 640, image_height: 480, fx_fy_cx_cy: [500, 500, 320, 240]}\n";
  const std::string pose = "polygon_from_camera: {rotation: [1, 0, 0, 0, -1, 0, 0, 0, -1], translation: [1, 1, 2]}\n";
  const Zone plain = ParseZone(camera + pose, "z.yaml");
  EXPECT_EQ(plain.floor_sigma_mm, 0);
  EXPECT_EQ(plain.floor_sigma_worst_mm, 0);
  Zone z = plain;
  z.floor_sigma_mm = 0.123456789;
  z.floor_sigma_worst_mm = 1.5;
  const std::string path = testing::TempDir() + "zone_sigma.yaml";
  SaveZone(path, z);
  const Zone g = LoadZone(path);
  EXPECT_DOUBLE_EQ(g.floor_sigma_mm, 0.123456789);
  EXPECT_DOUBLE_EQ(g.floor_sigma_worst_mm, 1.5);
  EXPECT_EQ(g.calibration_id, plain.calibration_id);
  try {
    ParseZone(camera + pose + "floor_sigma_mm: -1\n", "z.yaml");
    FAIL();
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("z.yaml: floor_sigma_mm: expected a finite number in [0, "), std::string::npos) << e.what();
  }
  try {
    ParseZone(camera + pose + "floor_sigma_worst: 1\n", "z.yaml");
    FAIL();
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean floor_sigma_worst_mm?"), std::string::npos) << e.what();
  }
}

// A zone file's text (a node's reply) parses as the file does; errors name the source given.
TEST(ZoneFile, ParseZoneReadsTheTextAndNamesTheSource) {
  Zone z;
  z.camera.width = 640;
  z.camera.height = 480;
  z.camera.fx = z.camera.fy = 500;
  z.camera.cx = 319.5;
  z.camera.cy = 239.5;
  z.polygon_from_camera.translation() = Eigen::Vector3d(1, 2, 2.2);
  const std::string path = testing::TempDir() + "text_zone.yaml";
  SaveZone(path, z);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Zone g = ParseZone(text, "tcp://pi-zone3:5560");
  EXPECT_EQ(g.calibration_id, LoadZone(path).calibration_id);
  EXPECT_TRUE(g.polygon_from_camera.isApprox(z.polygon_from_camera, 1e-15));
  for (const std::string bad : {"camera: [1, 2", "just text", "camera: {model: pinhole}"}) {
    try {
      ParseZone(bad, "tcp://pi-zone3:5560");
      FAIL() << bad;
    } catch (const util::ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("tcp://pi-zone3:5560", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace birdseye::vision

namespace birdseye::vision {
namespace {
TEST(ZoneFile, TheShippedExampleLoads) {
  const Zone z = LoadZone("deploy/examples/zone1.yaml");
  EXPECT_EQ(z.name, "zone1");
  EXPECT_EQ(z.camera.width, 960);
  EXPECT_TRUE(z.polygon_from_image.has_value());
}
}  // namespace
}  // namespace birdseye::vision
