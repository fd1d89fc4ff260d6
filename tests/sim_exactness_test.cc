// The simulator is exact: with the true camera, the pipeline recovers robot positions to a few
// hundredths of a millimetre on a 1280x720 scene with robots 8-20 cm tall, and refining the
// corners on undistorted edges is what gets it there. The scene is seeded: the figures are the
// same run to run, and the bounds sit at about 1.5-2x what is measured.
#include <gtest/gtest.h>

#include "core/vision/corner_refiner.h"
#include "core/vision/tag_detector.h"
#include "tests/scene_scoring.h"

namespace birdseye {
namespace {

// 30 frames of the default scene (1280x720 pinhole, robots 0.08, 0.14, 0.20 m tall, noise 1
// grey level, blur 0.5 px) with the true zone, corners refined or not; measured once per run.
const testing_util::ErrorStats& Measured(bool refined) {
  static const auto measure = [](bool refine) {
    sim::ZoneSceneOptions o;
    o.render.noise_sigma = 1.0;
    o.render.blur_sigma_px = 0.5;
    const sim::ZoneScene scene = sim::MakeZoneScene(o);
    pipeline::ZonePipelineOptions options;
    options.refiner.enabled = refine;
    const auto stats = testing_util::MeasureScene(scene, testing_util::TrueZone(scene), options, 30);
    std::printf("%s: truth %d detected %d mean %.4f mm p95 %.4f max %.4f yaw %.4f deg\n", refine ? "refined" : "unrefined",
                stats.truth, stats.detected, stats.mean_mm, stats.p95_mm, stats.max_mm, stats.mean_yaw_deg);
    return stats;
  };
  static const testing_util::ErrorStats with = measure(true), without = measure(false);
  return refined ? with : without;
}

TEST(SimExactness, TrueCameraRecoversRobotsWithinFourHundredthsOfAMillimetre) {
  const auto& stats = Measured(true);
  EXPECT_GE(stats.truth, 80);  // measured 90: 3 robots wholly in view in each of 30 frames
  EXPECT_EQ(stats.detected, stats.truth);
  // Measured: mean 0.0219 mm, p95 0.0552 mm, max 0.1620 mm, yaw 0.0352 deg.
  EXPECT_LE(stats.mean_mm, 0.04);
  EXPECT_LE(stats.p95_mm, 0.10);
  EXPECT_LE(stats.max_mm, 0.30);
  EXPECT_LE(stats.mean_yaw_deg, 0.06);
}

TEST(SimExactness, RefinedCornersBeatUnrefinedOnes) {
  const auto& refined = Measured(true);
  const auto& unrefined = Measured(false);
  EXPECT_EQ(unrefined.detected, unrefined.truth);
  // Measured unrefined: mean 0.0507 mm, p95 0.1170 mm, max 0.1521 mm, yaw 0.0522 deg; refined
  // corners halve the mean and the p95 (0.43x, 0.47x) and cut the yaw error by a third (0.67x).
  // The worst sample is no better (0.162 vs 0.152 mm), so it is not compared.
  EXPECT_LE(unrefined.mean_mm, 0.08);
  EXPECT_LT(refined.mean_mm, 0.6 * unrefined.mean_mm);
  EXPECT_LT(refined.p95_mm, 0.7 * unrefined.p95_mm);
  EXPECT_LT(refined.mean_yaw_deg, 0.85 * unrefined.mean_yaw_deg);
}

}  // namespace
}  // namespace birdseye
