#include "calib/intrinsics.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "calib/commands.h"
#include "core/geometry/camera_io.h"
#include "sim/scene.h"

namespace birdseye::calib {
namespace {

namespace fs = std::filesystem;

TEST(ParseDictionary, NamesAndNumbers) {
  EXPECT_EQ(ParseDictionary("DICT_4X4_50"), 0);
  EXPECT_EQ(ParseDictionary("DICT_6X6_250"), 10);
  EXPECT_EQ(ParseDictionary("DICT_7X7_1000"), 15);
  EXPECT_EQ(ParseDictionary("12"), 12);
  EXPECT_FALSE(ParseDictionary("DICT_6X5_250"));
}

// Calibrating from simulated views recovers the simulator's camera.
void ExpectRecovers(geometry::LensModel model, sim::BoardSpec board, double tolerance_rel, double tolerance_px) {
  sim::ZoneSceneOptions o;
  o.model = model;
  o.hfov_deg = model == geometry::LensModel::kFisheye ? 120 : 70;
  o.render.noise_sigma = 1.0;
  o.render.blur_sigma_px = 0.5;
  const auto scene = sim::MakeZoneScene(o);
  const sim::RayMap rays(scene.camera);
  BoardOptions b;
  b.kind = board.kind == sim::BoardSpec::Kind::kCharuco ? BoardOptions::Kind::kCharuco : BoardOptions::Kind::kChessboard;
  b.cols = board.cols;
  b.rows = board.rows;
  b.square = board.square;
  b.marker = board.marker;
  std::vector<ViewCorners> views;
  int k = 0;
  for (const auto& pose : sim::BoardPoses(scene.camera, board, 16, 5)) {
    std::string why;
    auto v = DetectBoard(sim::RenderBoardView(rays, pose, board, o.render, k), b, &why);
    if (v) {
      v->name = "view" + std::to_string(k);
      views.push_back(*v);
    }
    ++k;
  }
  EXPECT_GE(views.size(), 12u);
  std::string why;
  const auto r = CalibrateIntrinsics(views, cv::Size(o.width, o.height), model, &why);
  ASSERT_TRUE(r) << why;
  EXPECT_LT(r->rms_px, 0.3);
  std::printf("views %zu rms %.4f fx %.3f/%.3f fy %.3f/%.3f cx %.3f/%.3f cy %.3f/%.3f\n", views.size(), r->rms_px, r->camera.fx, scene.camera.fx, r->camera.fy, scene.camera.fy, r->camera.cx, scene.camera.cx, r->camera.cy, scene.camera.cy);
  EXPECT_NEAR(r->camera.fx / scene.camera.fx, 1.0, tolerance_rel);
  EXPECT_NEAR(r->camera.fy / scene.camera.fy, 1.0, tolerance_rel);
  EXPECT_NEAR(r->camera.cx, scene.camera.cx, tolerance_px);
  EXPECT_NEAR(r->camera.cy, scene.camera.cy, tolerance_px);
}

TEST(CalibrateIntrinsics, PinholeChessboardRecoversTheSimulatedCamera) {
  ExpectRecovers(geometry::LensModel::kPinhole, {}, 0.003, 2.0);
}

TEST(CalibrateIntrinsics, FisheyeChessboardRecoversTheSimulatedCamera) {
  ExpectRecovers(geometry::LensModel::kFisheye, {}, 0.005, 2.0);
}

TEST(CalibrateIntrinsics, PinholeCharucoRecoversTheSimulatedCamera) {
  sim::BoardSpec board;
  board.kind = sim::BoardSpec::Kind::kCharuco;
  board.cols = 7;
  board.rows = 5;
  board.square = 0.05;
  board.marker = 0.035;
  ExpectRecovers(geometry::LensModel::kPinhole, board, 0.005, 3.0);
}

TEST(RunIntrinsics, TheReadoutTimeGoesIntoTheCameraFileInBothFormats) {
  // A small camera and a few views: the calibration itself is tested above.
  sim::ZoneSceneOptions o;
  o.width = 480;
  o.height = 320;
  const auto scene = sim::MakeZoneScene(o);
  const sim::RayMap rays(scene.camera);
  const fs::path dir = fs::path(testing::TempDir()) / "intrinsics_readout";
  fs::remove_all(dir);
  fs::create_directories(dir / "views");
  int k = 0;
  for (const auto& pose : sim::BoardPoses(scene.camera, {}, 6, 5)) {
    cv::imwrite((dir / "views" / ("view" + std::to_string(k) + ".png")).string(), sim::RenderBoardView(rays, pose, {}, o.render, k));
    ++k;
  }
  IntrinsicsOptions io;
  io.images = (dir / "views").string();
  for (const std::string format : {"opencv", "ros"}) {
    io.format = format;
    io.out = (dir / ("camera_" + format + ".yaml")).string();
    io.readout_time_s = 0.025;
    ASSERT_EQ(RunIntrinsics(io), 0);
    EXPECT_EQ(geometry::LoadCamera(io.out).readout_time_s, 0.025) << format;
  }
  io.readout_time_s = 0;  // the default: a global shutter
  ASSERT_EQ(RunIntrinsics(io), 0);
  EXPECT_EQ(geometry::LoadCamera(io.out).readout_time_s, 0);
}

TEST(CalibrateIntrinsics, TooFewViewsIsAnError) {
  std::string why;
  EXPECT_FALSE(CalibrateIntrinsics({}, cv::Size(640, 480), geometry::LensModel::kPinhole, &why));
  EXPECT_NE(why.find("need at least 3"), std::string::npos);
}

}  // namespace
}  // namespace birdseye::calib
