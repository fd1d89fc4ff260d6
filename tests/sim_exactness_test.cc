// The simulator is exact: with the true camera, the pipeline recovers robot positions to within
// 0.3 mm mean on a 1280x720 scene with robots 8-20 cm tall.
#include <gtest/gtest.h>

#include "core/vision/corner_refiner.h"
#include "core/vision/tag_detector.h"
#include "tests/scene_scoring.h"

namespace birdseye {
namespace {

TEST(SimExactness, TrueCameraRecoversRobotsWithinThreeTenthsOfAMillimetre) {
  sim::ZoneSceneOptions o;  // 1280x720 pinhole, robots 0.08, 0.14, 0.20 m tall
  o.render.noise_sigma = 1.0;
  o.render.blur_sigma_px = 0.5;
  const sim::ZoneScene scene = sim::MakeZoneScene(o);
  pipeline::ZonePipelineOptions options;
  const auto stats = testing_util::MeasureScene(scene, testing_util::TrueZone(scene), options, 30);
  std::printf("truth %d detected %d mean %.4f mm p95 %.4f max %.4f yaw %.4f deg\n", stats.truth, stats.detected,
              stats.mean_mm, stats.p95_mm, stats.max_mm, stats.mean_yaw_deg);
  EXPECT_GE(stats.truth, 60);
  EXPECT_EQ(stats.detected, stats.truth);
  EXPECT_LE(stats.mean_mm, 0.3);
}

TEST(SimExactness, UnrefinedCornersForComparison) {
  sim::ZoneSceneOptions o;
  o.render.noise_sigma = 1.0;
  o.render.blur_sigma_px = 0.5;
  const sim::ZoneScene scene = sim::MakeZoneScene(o);
  pipeline::ZonePipelineOptions options;
  options.refiner.enabled = false;
  const auto stats = testing_util::MeasureScene(scene, testing_util::TrueZone(scene), options, 30);
  std::printf("unrefined: truth %d detected %d mean %.4f mm p95 %.4f max %.4f yaw %.4f deg\n", stats.truth,
              stats.detected, stats.mean_mm, stats.p95_mm, stats.max_mm, stats.mean_yaw_deg);
  EXPECT_EQ(stats.detected, stats.truth);
}

}  // namespace
}  // namespace birdseye

namespace birdseye {
namespace {

// Under a wide fisheye lens the tag edges are bent; refining on undistorted edge points puts
// corners much closer to their true projections than libapriltag's straight-line fit.
TEST(CornerRefiner, BeatsLibapriltagCornersUnderFisheyeDistortion) {
  sim::ZoneSceneOptions o;
  o.model = geometry::LensModel::kFisheye;
  o.hfov_deg = 130;
  o.camera_height = 1.4;
  o.robots = 0;
  o.floor_tag_size = 0.2;
  const sim::ZoneScene scene = sim::MakeZoneScene(o);
  const sim::ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, o.render);
  const cv::Mat frame = renderer.Render({}, 0);
  const auto detections = vision::TagDetector().Detect(frame);
  ASSERT_GE(detections.size(), 10u);
  const auto camera_from_polygon = scene.polygon_from_camera.inverse();
  double raw = 0, refined = 0;
  int n = 0;
  for (const auto& d : detections) {
    const auto c = vision::RefineCorners(frame, scene.camera, d, {});
    ASSERT_TRUE(c);
    EXPECT_TRUE(c->refined);
    const auto truth = *scene.layout.KnownTagCorners(d.id);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d t = *scene.camera.Project(camera_from_polygon * truth[k]);
      raw += (d.corners[k] - t).norm();
      refined += (c->pixels[k] - t).norm();
      ++n;
    }
  }
  std::printf("fisheye corners: libapriltag %.4f px, refined %.4f px mean\n", raw / n, refined / n);
  EXPECT_LT(refined / n, 0.05);
  EXPECT_LT(refined, 0.5 * raw);
}

}  // namespace
}  // namespace birdseye
