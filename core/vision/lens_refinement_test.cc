// The joint pose-and-lens fit against exact synthetic geometry: it recovers a lens the prior
// got wrong at the edges, the held-out check sees the difference (and sees none when the prior
// is right), and the covariance propagated to the floor agrees with the spread of floor errors
// over many noisy registrations (seeded Monte Carlo).
#include "core/vision/lens_refinement.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace birdseye::vision {
namespace {

using geometry::CameraModel;
using geometry::Isometry3;

CameraModel Pinhole() {
  CameraModel c;
  c.width = 800;
  c.height = 450;
  c.fx = 572.3;
  c.fy = 571.4;
  c.cx = 403.2;
  c.cy = 221.6;
  c.distortion = {-0.11, 0.028, 0.0004, -0.0003, -0.002};
  return c;
}

// A camera 2.2 m above the floor looking down, tilted 4 degrees.
Isometry3 CameraFromPolygon() {
  Eigen::Matrix3d nadir;
  nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  Isometry3 polygon_from_camera = Isometry3::Identity();
  polygon_from_camera.linear() = Eigen::AngleAxisd(4 * M_PI / 180, Eigen::Vector3d(0.76, 0.64, 0)).toRotationMatrix() * nadir;
  polygon_from_camera.translation() = Eigen::Vector3d(2.0, 1.3, 2.2);
  return polygon_from_camera.inverse();
}

// 12 floor tags of 0.12 m on a 4 x 3 grid over the view, exact pixels.
std::vector<TagCorrespondence> FloorTags(const CameraModel& camera, const Isometry3& camera_from_polygon) {
  std::vector<TagCorrespondence> tags;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 4; ++i) {
      TagCorrespondence t;
      t.id = static_cast<int>(tags.size());
      const double x = 0.35 + 1.1 * i, y = 0.55 + 0.75 * j, s = 0.12;
      t.corners = {Eigen::Vector3d(x, y, 0), Eigen::Vector3d(x + s, y, 0), Eigen::Vector3d(x + s, y + s, 0), Eigen::Vector3d(x, y + s, 0)};
      for (int c = 0; c < 4; ++c) t.pixels[c] = *camera.Project(camera_from_polygon * t.corners[c]);
      tags.push_back(t);
    }
  }
  return tags;
}

std::vector<TagCorrespondence> Noisy(std::vector<TagCorrespondence> tags, double sigma_px, std::mt19937* rng) {
  std::normal_distribution<double> noise(0, sigma_px);
  for (auto& t : tags) {
    for (auto& p : t.pixels) p += Eigen::Vector2d(noise(*rng), noise(*rng));
  }
  return tags;
}

TEST(FitPoseAndLens, ExactCornersAndTheTrueLensGiveTheTruePose) {
  const CameraModel camera = Pinhole();
  const Isometry3 truth = CameraFromPolygon();
  Isometry3 start = truth;
  start.translation() += Eigen::Vector3d(0.01, -0.02, 0.03);
  const PoseLensFit fit = FitPoseAndLens(camera, FloorTags(camera, truth), start, LensRefinementOptions{}, true);
  EXPECT_LT((fit.camera_from_polygon.translation() - truth.translation()).norm(), 1e-7);
  EXPECT_LT(std::abs(fit.camera.fx - camera.fx), 1e-4);
  EXPECT_LT(fit.rms_px, 1e-6);
  EXPECT_EQ(fit.free.size(), 9u);
  EXPECT_EQ(fit.covariance.rows(), 15);
}

// A prior whose radial distortion is off (as a board seen only in the middle leaves it): the
// floor's corners pull the lens back, and the held-out tags say so.
TEST(HeldOut, SeesAWrongLensAndNoGainFromTheRightOne) {
  const CameraModel truth = Pinhole();
  const Isometry3 pose = CameraFromPolygon();
  std::mt19937 rng(7);
  const auto tags = Noisy(FloorTags(truth, pose), 0.05, &rng);
  LensRefinementOptions options;
  CameraModel wrong = truth;
  wrong.distortion[0] = -0.09;
  wrong.distortion[1] = 0.0;
  const HeldOutScores bad = HeldOut(wrong, tags, pose, options);
  EXPECT_EQ(bad.tags, 12);
  EXPECT_LT(bad.refined_px, 0.5 * bad.prior_px) << bad.prior_px << " -> " << bad.refined_px;
  EXPECT_LT(bad.refined_mm, 0.5 * bad.prior_mm);
  const HeldOutScores good = HeldOut(truth, tags, pose, options);
  EXPECT_GT(good.refined_px, (1 - options.min_gain) * good.prior_px) << good.prior_px << " -> " << good.refined_px;
  // Refined on every tag, the wrong lens comes back near the true one.
  const PoseLensFit fit = FitPoseAndLens(wrong, tags, pose, options, true);
  EXPECT_NEAR(fit.camera.distortion[0], truth.distortion[0], 0.01);
  EXPECT_LT(fit.rms_px, 0.1);
}

// Floor error at the centre and the worst corner over seeded noisy registrations against the
// propagated 1 sigma: pose only (the lens known), and pose with the lens (the prior itself drawn
// from its stated sigma, so that the prior is honest).
void MonteCarlo(bool refine_lens) {
  const CameraModel truth = Pinhole();
  const Isometry3 pose = CameraFromPolygon();
  const auto exact = FloorTags(truth, pose);
  LensRefinementOptions options;
  const double kNoisePx = 0.3;
  options.corner_sigma_px = kNoisePx;
  options.distortion_sigma = 0.01;
  std::mt19937 rng(11);
  std::normal_distribution<double> unit(0, 1);
  const PoseLensFit reference = FitPoseAndLens(truth, Noisy(exact, kNoisePx, &rng), pose, options, refine_lens);
  const FloorSigma where = PropagateToFloor(reference);
  const Eigen::Vector2d centre((truth.width - 1) / 2.0, (truth.height - 1) / 2.0);
  Eigen::Vector2d true_centre, true_worst;
  ASSERT_TRUE(FloorAtPixel(truth, pose, centre, &true_centre));
  ASSERT_TRUE(FloorAtPixel(truth, pose, where.worst_pixel, &true_worst));
  const int kTrials = 300;
  double sum_centre = 0, sum_worst = 0, predicted_centre = 0, predicted_worst = 0;
  for (int i = 0; i < kTrials; ++i) {
    CameraModel prior = truth;
    if (refine_lens) {
      prior.fx += options.focal_sigma * truth.fx * unit(rng);
      prior.fy += options.focal_sigma * truth.fy * unit(rng);
      prior.cx += options.centre_sigma_px * unit(rng);
      prior.cy += options.centre_sigma_px * unit(rng);
      for (auto& d : prior.distortion) d += options.distortion_sigma * unit(rng);
    }
    const PoseLensFit fit = FitPoseAndLens(prior, Noisy(exact, kNoisePx, &rng), pose, options, refine_lens);
    Eigen::Vector2d at_centre, at_worst;
    ASSERT_TRUE(FloorAtPixel(fit.camera, fit.camera_from_polygon, centre, &at_centre));
    ASSERT_TRUE(FloorAtPixel(fit.camera, fit.camera_from_polygon, where.worst_pixel, &at_worst));
    sum_centre += (at_centre - true_centre).squaredNorm();
    sum_worst += (at_worst - true_worst).squaredNorm();
    FloorSigma s = PropagateToFloor(fit);
    predicted_centre += s.centre_mm / kTrials;
    predicted_worst += s.worst_mm / kTrials;
  }
  const double rms_centre = 1000 * std::sqrt(sum_centre / kTrials), rms_worst = 1000 * std::sqrt(sum_worst / kTrials);
  std::printf("%s: centre predicted %.3f mm, spread %.3f mm; worst corner predicted %.3f mm, spread %.3f mm\n",
              refine_lens ? "pose and lens" : "pose only", predicted_centre, rms_centre, predicted_worst, rms_worst);
  EXPECT_NEAR(predicted_centre / rms_centre, 1, 0.3);
  EXPECT_NEAR(predicted_worst / rms_worst, 1, 0.3);
  EXPECT_GT(predicted_worst, predicted_centre);
}

TEST(PropagateToFloor, PoseOnlySigmaMatchesTheMonteCarloSpread) { MonteCarlo(false); }
TEST(PropagateToFloor, PoseAndLensSigmaMatchesTheMonteCarloSpread) { MonteCarlo(true); }

}  // namespace
}  // namespace birdseye::vision
