// Camera bumps of scene and world files: read back as written, refused with the entry and key
// named, applied to the true pose from their time on and cumulatively.
#include "sim/scene.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/util/config_error.h"
#include "sim/world.h"

namespace birdseye::sim {
namespace {

namespace fs = std::filesystem;

std::string Write(const std::string& name, const std::string& text) {
  const fs::path path = fs::path(testing::TempDir()) / name;
  std::ofstream(path) << text;
  return path.string();
}

// The ConfigError's what() of loading path, "" when it loads.
template <typename Load>
std::string ErrorOf(Load load, const std::string& path) {
  try {
    load(path);
  } catch (const util::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneBumps, ReadBackAsWritten) {
  ZoneSceneOptions o;
  o.bumps = {{20, "", 0.003, 0, 0, 0, 0.2, 0}, {35.5, "", 0, -0.001, 0.002, 0.1, 0, -0.3}};
  const std::string path = (fs::path(testing::TempDir()) / "bumps_scene.yaml").string();
  SaveSceneOptions(path, o);
  const ZoneSceneOptions back = LoadSceneOptions(path);
  ASSERT_EQ(back.bumps.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.bumps[i].t_s, o.bumps[i].t_s);
    EXPECT_EQ(back.bumps[i].zone, "");
    EXPECT_EQ(back.bumps[i].dx, o.bumps[i].dx);
    EXPECT_EQ(back.bumps[i].dy, o.bumps[i].dy);
    EXPECT_EQ(back.bumps[i].dz, o.bumps[i].dz);
    EXPECT_EQ(back.bumps[i].droll_deg, o.bumps[i].droll_deg);
    EXPECT_EQ(back.bumps[i].dpitch_deg, o.bumps[i].dpitch_deg);
    EXPECT_EQ(back.bumps[i].dyaw_deg, o.bumps[i].dyaw_deg);
  }
  // No bumps: no key written, none read.
  SaveSceneOptions(path, ZoneSceneOptions{});
  EXPECT_TRUE(LoadSceneOptions(path).bumps.empty());
}

TEST(SceneBumps, RefusedWithTheEntryAndKeyNamed) {
  const auto load = [](const std::string& p) { LoadSceneOptions(p); };
  EXPECT_NE(ErrorOf(load, Write("b1.yaml", "bumps: {t: 3}\n")).find("bumps: expected a list"), std::string::npos);
  EXPECT_NE(ErrorOf(load, Write("b2.yaml", "bumps:\n  - {t: 3}\n  - {dx: 0.1}\n")).find("bumps[1].t: missing"), std::string::npos);
  EXPECT_NE(ErrorOf(load, Write("b3.yaml", "bumps:\n  - {t: 3, dpitchh: 0.1}\n")).find("bumps[0].dpitchh: unknown key"),
            std::string::npos);
  EXPECT_NE(ErrorOf(load, Write("b4.yaml", "bumps:\n  - {t: -1}\n")).find("bumps[0].t"), std::string::npos);
  EXPECT_NE(ErrorOf(load, Write("b5.yaml", "bumps:\n  - {t: 1, dx: abc}\n")).find("bumps[0].dx"), std::string::npos);
  EXPECT_NE(ErrorOf(load, Write("b6.yaml", "bumps:\n  - {t: 1, zone: zone1}\n")).find("bumps[0].zone: unknown key"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(load, Write("b7.yaml", "bumps:\n  - {t: 1, dx: 0.002, dyaw: 0.5}\n")), "");
}

TEST(SceneBumps, AppliedFromTheirTimeOnAndCumulative) {
  geometry::Isometry3 pose = geometry::Isometry3::Identity();
  pose.translation() = Eigen::Vector3d(1, 2, 2.2);
  const std::vector<CameraBump> bumps = {{30, "", 0, 0.002, 0, 0, 0, 0}, {10, "", 0.001, 0, 0, 0, 0, 90}};
  EXPECT_TRUE(BumpedPose(pose, bumps, 9.99).isApprox(pose, 0));
  EXPECT_EQ(BumpsBefore(bumps, 9.99), 0u);
  const geometry::Isometry3 at10 = BumpedPose(pose, bumps, 10);
  EXPECT_EQ(BumpsBefore(bumps, 10), 1u);
  EXPECT_NEAR((at10.translation() - Eigen::Vector3d(1.001, 2, 2.2)).norm(), 0, 1e-12);
  // 90 degrees of yaw about the polygon's z through the camera centre: camera x turns to polygon y.
  EXPECT_NEAR((at10.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0, 1e-12);
  const geometry::Isometry3 at30 = BumpedPose(pose, bumps, 45);
  EXPECT_EQ(BumpsBefore(bumps, 45), 2u);
  EXPECT_NEAR((at30.translation() - Eigen::Vector3d(1.001, 2.002, 2.2)).norm(), 0, 1e-12);
  EXPECT_TRUE(at30.linear().isApprox(at10.linear(), 1e-12));
  // Another zone's bumps do not apply.
  EXPECT_TRUE(BumpedPose(pose, bumps, 45, "zone2").isApprox(pose, 0));
}

TEST(SceneBumps, WorldBumpsNameTheirCamera) {
  WorldOptions o;
  o.bumps = {{5, "zone2", 0.004, 0, 0, 0, 0, 0}};
  const std::string path = (fs::path(testing::TempDir()) / "bumps_world.yaml").string();
  SaveWorldOptions(path, o);
  const World world = MakeWorld(LoadWorldOptions(path));
  ASSERT_EQ(world.options.bumps.size(), 1u);
  EXPECT_EQ(world.options.bumps[0].zone, "zone2");
  // The camera's scene holds its own bumps only.
  EXPECT_TRUE(CameraScene(world, 0).options.bumps.empty());
  const ZoneScene zone2 = CameraScene(world, 1);
  ASSERT_EQ(zone2.options.bumps.size(), 1u);
  EXPECT_NEAR((TruePoseAt(zone2, 6).translation() - zone2.polygon_from_camera.translation()).norm(), 0.004, 1e-12);
  EXPECT_TRUE(TruePoseAt(zone2, 4).isApprox(zone2.polygon_from_camera, 0));

  const auto load = [](const std::string& p) { LoadWorldOptions(p); };
  EXPECT_NE(ErrorOf(load, Write("w1.yaml", "kind: world\nbumps:\n  - {t: 1, dx: 0.1}\n")).find("bumps[0].zone: missing"),
            std::string::npos);
  EXPECT_NE(ErrorOf(load, Write("w2.yaml", "kind: world\nbumps:\n  - {t: 1, zone: zone7}\n")).find("bumps[0].zone: expected a camera zone1..zone6"),
            std::string::npos);
}

// The real-camera keys round-trip through scene and world files, and a bad value is refused
// with the file and key named.
TEST(SceneCamera, RealCameraKeysReadBackAsWritten) {
  ZoneSceneOptions o;
  o.readout_time_s = 0.025;
  o.render.exposure_s = 0.004;
  o.render.exposure_samples = 12;
  o.render.jpeg_quality = 85;
  o.render.gain = 3;
  o.render.read_noise = 0.9;
  o.render.full_well = 6000;
  o.render.defocus_px = 0.8;
  o.render.vignetting = 0.25;
  o.render.tag_scale = 1.01;
  o.render.tag_height_error = -0.004;
  o.render.tag_tilt_deg = 2;
  o.render.survey_sigma = 0.001;
  const std::string path = (fs::path(testing::TempDir()) / "camera_scene.yaml").string();
  SaveSceneOptions(path, o);
  const ZoneSceneOptions b = LoadSceneOptions(path);
  EXPECT_EQ(b.readout_time_s, 0.025);
  EXPECT_EQ(MakeZoneScene(b).camera.readout_time_s, 0.025);
  const RenderOptions& r = b.render;
  EXPECT_EQ(r.exposure_s, 0.004);
  EXPECT_EQ(r.exposure_samples, 12);
  EXPECT_EQ(r.jpeg_quality, 85);
  EXPECT_EQ(r.gain, 3);
  EXPECT_EQ(r.read_noise, 0.9);
  EXPECT_EQ(r.full_well, 6000);
  EXPECT_EQ(r.defocus_px, 0.8);
  EXPECT_EQ(r.vignetting, 0.25);
  EXPECT_EQ(r.tag_scale, 1.01);
  EXPECT_EQ(r.tag_height_error, -0.004);
  EXPECT_EQ(r.tag_tilt_deg, 2);
  EXPECT_EQ(r.survey_sigma, 0.001);

  WorldOptions w;
  w.readout_time_s = 0.03;
  w.render.jpeg_quality = 70;
  const std::string world_path = (fs::path(testing::TempDir()) / "camera_world.yaml").string();
  SaveWorldOptions(world_path, w);
  const World world = MakeWorld(LoadWorldOptions(world_path));
  EXPECT_EQ(world.options.render.jpeg_quality, 70);
  for (const auto& cam : world.cameras) EXPECT_EQ(cam.camera.readout_time_s, 0.03);
  EXPECT_EQ(CameraScene(world, 1).options.readout_time_s, 0.03);
  EXPECT_EQ(CameraScene(world, 0).options.render.survey_seed, CameraScene(world, 1).options.render.survey_seed);
}

TEST(SceneCamera, BadRealCameraValuesAreRefusedByName) {
  const auto load = [](const std::string& p) { LoadSceneOptions(p); };
  const std::pair<const char*, const char*> cases[] = {{"jpeg_quality: 101\n", "jpeg_quality"}, {"gain: 0.5\n", "gain"},
                                                       {"readout_time: 2\n", "readout_time"},  {"exposure: -0.1\n", "exposure"},
                                                       {"vignetting: 1.5\n", "vignetting"},    {"tag_scale: 3\n", "tag_scale"},
                                                       {"survey_sigma: .nan\n", "survey_sigma"}, {"exposure_samples: 300\n", "exposure_samples"},
                                                       {"exposur: 0.01\n", "exposure"}};
  for (const auto& [text, key] : cases) {
    const std::string path = Write("bad_camera.yaml", text);
    const std::string what = ErrorOf(load, path);
    EXPECT_NE(what.find(path), std::string::npos) << text << what;
    EXPECT_NE(what.find(key), std::string::npos) << text << what;
  }
  const auto load_world = [](const std::string& p) { LoadWorldOptions(p); };
  const std::string what = ErrorOf(load_world, Write("bad_world.yaml", "kind: world\njpeg_quality: -1\n"));
  EXPECT_NE(what.find("jpeg_quality"), std::string::npos) << what;
}

}  // namespace
}  // namespace birdseye::sim
