// The corner refiner against exact corners: one tag rendered through a strongly distorted lens by
// tracing every sub-pixel's ray to the tag's plane (no simulator, only the camera model), so the
// true corners are the projections of the tag's 3D corners.
#include "core/vision/corner_refiner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/geometry/camera_model.h"
#include "core/vision/tag_detector.h"

namespace birdseye::vision {
namespace {

constexpr double kBlack = 30, kWhite = 220;  // grey levels of the print

// A square tag of black-square edge `size_m` centred at `centre_in_camera`, its printed x axis
// along `x_axis` and y axis (down the print) along `y_axis` (unit, orthogonal), both in the camera
// frame.
struct TagPlane {
  Eigen::Vector3d centre_in_camera;
  Eigen::Vector3d x_axis, y_axis;
  double size_m = 0.2;
  int id = 0;

  // The four corners of the black square in the camera frame.
  std::array<Eigen::Vector3d, 4> Corners() const {
    std::array<Eigen::Vector3d, 4> c;
    const double h = size_m / 2;
    const int sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; ++k) c[k] = centre_in_camera + sx[k] * h * x_axis + sy[k] * h * y_axis;
    return c;
  }
};

// Renders the tag (on white paper) by averaging `ss` x `ss` rays per pixel inside the tag's
// bounding box (grown by 4 px); the rest of the image is paper.
cv::Mat Render(const geometry::CameraModel& camera, const TagPlane& tag, int ss) {
  cv::Mat pattern = TagPattern(tag.id);
  EXPECT_EQ(pattern.cols, 10);
  const double cell = tag.size_m / TagBlackCells();
  const double half = pattern.cols / 2.0;  // cells from the centre to the pattern's border
  const Eigen::Vector3d normal = tag.x_axis.cross(tag.y_axis);
  // Bounding box from points along the pattern's outer border (edges bend under distortion).
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int side = 0; side < 4; ++side) {
    for (int i = 0; i <= 200; ++i) {
      const double t = -half + 2 * half * i / 200.0;
      const double a = side < 2 ? t : (side == 2 ? -half : half), b = side < 2 ? (side == 0 ? -half : half) : t;
      const auto p = camera.Project(tag.centre_in_camera + a * cell * tag.x_axis + b * cell * tag.y_axis);
      EXPECT_TRUE(p);
      u0 = std::min(u0, p->x()), u1 = std::max(u1, p->x()), v0 = std::min(v0, p->y()), v1 = std::max(v1, p->y());
    }
  }
  cv::Mat image(camera.height, camera.width, CV_8UC1, cv::Scalar(kWhite));
  const int x0 = std::max(0, static_cast<int>(u0) - 4), x1 = std::min(camera.width - 1, static_cast<int>(u1) + 4);
  const int y0 = std::max(0, static_cast<int>(v0) - 4), y1 = std::min(camera.height - 1, static_cast<int>(v1) + 4);
  Eigen::Vector2d previous = *camera.Undistort(Eigen::Vector2d(x0, y0));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      double sum = 0;
      for (int j = 0; j < ss; ++j) {
        for (int i = 0; i < ss; ++i) {
          const Eigen::Vector2d pixel(x - 0.5 + (i + 0.5) / ss, y - 0.5 + (j + 0.5) / ss);
          const auto n = camera.Undistort(pixel, &previous);
          EXPECT_TRUE(n) << pixel.transpose();
          previous = *n;
          const Eigen::Vector3d ray(n->x(), n->y(), 1);
          const Eigen::Vector3d hit = ray * (normal.dot(tag.centre_in_camera) / normal.dot(ray));
          const double a = (hit - tag.centre_in_camera).dot(tag.x_axis) / cell + half;
          const double b = (hit - tag.centre_in_camera).dot(tag.y_axis) / cell + half;
          const int col = static_cast<int>(std::floor(a)), row = static_cast<int>(std::floor(b));
          const bool inside = col >= 0 && row >= 0 && col < pattern.cols && row < pattern.rows;
          sum += inside && pattern.at<uint8_t>(row, col) < 128 ? kBlack : kWhite;
        }
      }
      image.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(sum / (ss * ss));
    }
  }
  return image;
}

struct CornerErrors {
  double raw_mean_px = 0, refined_mean_px = 0, refined_max_px = 0;
};

// Detects the one tag, refines its corners and measures both against the true corners (each
// detected corner against the nearest true one, so the test does not lean on corner order).
CornerErrors Measure(const geometry::CameraModel& camera, const TagPlane& tag, const char* label) {
  const cv::Mat image = Render(camera, tag, 4);
  const auto detections = TagDetector().Detect(image);
  CornerErrors e;
  EXPECT_EQ(detections.size(), 1u) << label;
  if (detections.size() != 1) return e;
  EXPECT_EQ(detections[0].id, tag.id);
  const auto refined = RefineCorners(image, camera, detections[0], {});
  EXPECT_TRUE(refined && refined->refined) << label;
  if (!refined || !refined->refined) return e;
  std::array<Eigen::Vector2d, 4> truth;
  const auto corners = tag.Corners();
  for (int k = 0; k < 4; ++k) truth[k] = *camera.Project(corners[k]);
  auto nearest = [&](const Eigen::Vector2d& p) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : truth) best = std::min(best, (p - t).norm());
    return best;
  };
  for (int k = 0; k < 4; ++k) {
    e.raw_mean_px += nearest(detections[0].corners[k]) / 4;
    const double r = nearest(refined->pixels[k]);
    e.refined_mean_px += r / 4;
    e.refined_max_px = std::max(e.refined_max_px, r);
    // The normalized corners are the refined pixels undistorted.
    EXPECT_LT((camera.Distort(refined->normalized[k]) - refined->pixels[k]).norm(), 1e-6);
  }
  std::printf("%s: libapriltag %.4f px, refined %.4f px mean (%.4f px worst)\n", label, e.raw_mean_px,
              e.refined_mean_px, e.refined_max_px);
  return e;
}

// A tag off the optical axis, where the lens bends its edges most, tilted 15 degrees.
TagPlane OffAxisTag(double x_m, double y_m, double z_m) {
  TagPlane tag;
  tag.centre_in_camera = Eigen::Vector3d(x_m, y_m, z_m);
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(15 * M_PI / 180, Eigen::Vector3d(0.6, 0.8, 0)).toRotationMatrix();
  tag.x_axis = tilt * Eigen::Vector3d::UnitX();
  tag.y_axis = tilt * Eigen::Vector3d::UnitY();
  tag.size_m = 0.16;
  tag.id = 7;
  return tag;
}

// Bounds: the refiner fits straight lines to undistorted edge points, so on an exact rendering
// its corners are limited by the edge sampling (4x4 rays per pixel quantise the edge to ~1/16 of a
// pixel's area), well under 0.1 px; libapriltag fits lines in the raw image, where the lens bends
// them, and its corners are off by about a quarter of a pixel here.
geometry::CameraModel Camera800x600(geometry::LensModel model, double f_px, double cx, double cy,
                                    std::vector<double> distortion) {
  geometry::CameraModel camera;
  camera.model = model;
  camera.width = 800;
  camera.height = 600;
  camera.fx = camera.fy = f_px;
  camera.cx = cx;
  camera.cy = cy;
  camera.distortion = std::move(distortion);
  std::string why;
  EXPECT_TRUE(camera.Check(&why)) << why;
  return camera;
}

void ExpectWithinATenthOfAPixelAndBetterThanLibapriltag(const CornerErrors& e) {
  EXPECT_LT(e.refined_mean_px, 0.1);
  EXPECT_LT(e.refined_max_px, 0.15);
  EXPECT_LT(e.refined_mean_px, 0.5 * e.raw_mean_px);
}

TEST(CornerRefiner, FisheyeCornersWithinATenthOfAPixelAndBetterThanLibapriltag) {
  // About 140 degrees across the width.
  const auto camera = Camera800x600(geometry::LensModel::kFisheye, 330, 401.3, 297.8, {0.02, -0.01, 0.002, 0});
  ExpectWithinATenthOfAPixelAndBetterThanLibapriltag(Measure(camera, OffAxisTag(0.75, -0.35, 0.9), "fisheye"));
}

TEST(CornerRefiner, PinholeWithStrongBarrelDistortionCornersWithinATenthOfAPixel) {
  const auto camera = Camera800x600(geometry::LensModel::kPinhole, 480, 398.6, 302.1, {-0.32, 0.11, 0.0005, -0.0003, -0.015});
  ExpectWithinATenthOfAPixelAndBetterThanLibapriltag(Measure(camera, OffAxisTag(-0.45, 0.3, 1.0), "pinhole k1 -0.32"));
}

TEST(CornerRefiner, DisabledGivesLibapriltagsCornersUndistorted) {
  const auto camera = Camera800x600(geometry::LensModel::kPinhole, 480, 400, 300, {-0.32, 0.11, 0, 0, 0});
  const cv::Mat image = Render(camera, OffAxisTag(-0.45, 0.3, 1.0), 2);
  const auto detections = TagDetector().Detect(image);
  ASSERT_EQ(detections.size(), 1u);
  CornerRefinerOptions options;
  options.enabled = false;
  const auto c = RefineCorners(image, camera, detections[0], options);
  ASSERT_TRUE(c);
  EXPECT_FALSE(c->refined);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(c->pixels[k], detections[0].corners[k]);
    EXPECT_LT((camera.Distort(c->normalized[k]) - detections[0].corners[k]).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace birdseye::vision
