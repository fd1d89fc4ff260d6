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
