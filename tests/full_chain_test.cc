// The full chain with estimated calibration, as a user runs it: simulated board views ->
// intrinsics -> a floor view -> zone registration -> the pipeline on robot frames, scored
// against the simulator's truth. Also the published method's floor homography on the same
// frames, which ignores tag height and is centimetres off for raised tags.
#include <gtest/gtest.h>

#include "calib/intrinsics.h"
#include "calib/zone_calib.h"
#include "tests/scene_scoring.h"

namespace birdseye {
namespace {

struct ChainResult {
  testing_util::ErrorStats ray, homography;
  double zone_rms_px = 0;
};

ChainResult RunChain(sim::ZoneSceneOptions o, int frames) {
  o.render.noise_sigma = 1.5;
  o.render.blur_sigma_px = 0.6;
  const sim::ZoneScene scene = sim::MakeZoneScene(o);
  // Intrinsics from 16 chessboard views.
  const sim::RayMap rays(scene.camera);
  sim::BoardSpec board;
  calib::BoardOptions b;
  std::vector<calib::ViewCorners> views;
  sim::RenderOptions board_render = o.render;
  board_render.supersample = 3;
  int k = 0;
  for (const auto& pose : sim::BoardPoses(scene.camera, board, 16, o.seed + 3)) {
    std::string why;
    auto v = calib::DetectBoard(sim::RenderBoardView(rays, pose, board, board_render, k++), b, &why);
    if (v) views.push_back(*v);
  }
  std::string why;
  const auto intrinsics = calib::CalibrateIntrinsics(views, cv::Size(o.width, o.height), o.model, &why);
  EXPECT_TRUE(intrinsics) << why;
  if (!intrinsics) return {};
  // Zone registration from a floor view without robots.
  const sim::ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, o.render);
  calib::ZoneCalibOptions zo;
  const auto zone = calib::CalibrateZone(intrinsics->camera, scene.layout, renderer.Render({}, 999), zo, &why);
  EXPECT_TRUE(zone) << why;
  if (!zone) return {};
  ChainResult r;
  r.zone_rms_px = zone->zone.residual_px;
  pipeline::ZonePipelineOptions options;
  r.ray = testing_util::MeasureScene(scene, zone->zone, options, frames);
  options.mapper.mode = vision::MappingMode::kFloorHomography;
  r.homography = testing_util::MeasureScene(scene, zone->zone, options, frames);
  std::printf("%s %dx%d: zone rms %.3f px; ray: %d/%d found, mean %.3f mm p95 %.3f; homography: mean %.2f mm p95 %.2f\n",
              geometry::ToString(o.model).c_str(), o.width, o.height, r.zone_rms_px, r.ray.detected, r.ray.truth,
              r.ray.mean_mm, r.ray.p95_mm, r.homography.mean_mm, r.homography.p95_mm);
  return r;
}

TEST(FullChain, PinholeEstimatedCalibrationWithinOneMillimetre) {
  sim::ZoneSceneOptions o;
  const ChainResult r = RunChain(o, 20);
  EXPECT_GE(r.ray.truth, 40);
  EXPECT_EQ(r.ray.detected, r.ray.truth);
  EXPECT_LE(r.ray.mean_mm, 1.0);
  // Robots stand 8-20 cm tall: the floor homography is off by centimetres, ours by far less.
  EXPECT_GT(r.homography.mean_mm, 10.0);
  EXPECT_GT(r.homography.mean_mm, 20 * r.ray.mean_mm);
}

TEST(FullChain, FisheyeEstimatedCalibrationWithinThreeMillimetres) {
  sim::ZoneSceneOptions o;
  o.model = geometry::LensModel::kFisheye;
  o.hfov_deg = 120;
  o.camera_height = 1.6;
  const ChainResult r = RunChain(o, 20);
  EXPECT_GE(r.ray.truth, 40);
  EXPECT_EQ(r.ray.detected, r.ray.truth);
  EXPECT_LE(r.ray.mean_mm, 3.0);
  EXPECT_GT(r.homography.mean_mm, r.ray.mean_mm);
}

TEST(FullChain, FloorLevelTagsMakeBothMethodsAgree) {
  // Control: with tags at floor level (height 0) the homography is not biased by height.
  sim::ZoneSceneOptions o;
  o.robots = 3;
  sim::ZoneScene scene = sim::MakeZoneScene(o);
  for (auto& r : scene.layout.robots) r.height = 0.0;
  pipeline::ZonePipelineOptions options;
  options.mapper.mode = vision::MappingMode::kFloorHomography;
  vision::Zone zone = testing_util::TrueZone(scene);
  // The homography from the true camera's view of the floor tags' lower-left corners.
  const sim::ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, o.render);
  calib::ZoneCalibOptions zo;
  std::string why;
  const auto z = calib::CalibrateZone(scene.camera, scene.layout, renderer.Render({}, 0), zo, &why);
  ASSERT_TRUE(z) << why;
  zone.polygon_from_image = z->zone.polygon_from_image;
  const auto stats = testing_util::MeasureScene(scene, zone, options, 10);
  std::printf("homography at floor level: mean %.3f mm\n", stats.mean_mm);
  EXPECT_LT(stats.mean_mm, 3.0);
}

}  // namespace
}  // namespace birdseye
