#include "core/geometry/camera_model.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "core/geometry/pose.h"

namespace birdseye::geometry {
namespace {

CameraModel Pinhole8() {
  CameraModel c;
  c.width = 1280;
  c.height = 720;
  c.fx = 910.5;
  c.fy = 908.2;
  c.cx = 641.3;
  c.cy = 358.9;
  c.distortion = {-0.31, 0.12, 0.0008, -0.0005, -0.02, 0.01, 0.002, 0.001};
  return c;
}

CameraModel Fisheye() {
  CameraModel c;
  c.model = LensModel::kFisheye;
  c.width = 1280;
  c.height = 720;
  c.fx = 520.0;
  c.fy = 521.5;
  c.cx = 639.0;
  c.cy = 361.0;
  c.distortion = {0.05, -0.012, 0.004, -0.0008};
  return c;
}

std::vector<cv::Point3d> RandomPoints(int n, double half_angle) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-std::tan(half_angle), std::tan(half_angle));
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng) * 2.0, u(rng) * 1.2, 2.0);
  return pts;
}

TEST(CameraModel, PinholeProjectMatchesOpenCv) {
  const CameraModel c = Pinhole8();
  const auto pts = RandomPoints(200, 0.5);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.CameraMatrix(), c.DistCoeffs(),
                    expected);
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto p = c.Project({pts[i].x, pts[i].y, pts[i].z});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->x(), expected[i].x, 1e-9);
    EXPECT_NEAR(p->y(), expected[i].y, 1e-9);
  }
}

TEST(CameraModel, FisheyeProjectMatchesOpenCv) {
  const CameraModel c = Fisheye();
  const auto pts = RandomPoints(200, 1.1);
  std::vector<cv::Point2d> expected;
  cv::fisheye::projectPoints(pts, expected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                             c.CameraMatrix(), c.DistCoeffs());
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto p = c.Project({pts[i].x, pts[i].y, pts[i].z});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->x(), expected[i].x, 1e-8);
    EXPECT_NEAR(p->y(), expected[i].y, 1e-8);
  }
}

class UndistortRoundTrip : public testing::TestWithParam<CameraModel> {};

TEST_P(UndistortRoundTrip, EveryPixelOfTheImageReturnsToItself) {
  const CameraModel c = GetParam();
  double worst = 0;
  for (int v = 0; v <= c.height; v += 24) {
    for (int u = 0; u <= c.width; u += 24) {
      const auto n = c.Undistort({u, v});
      ASSERT_TRUE(n) << u << "," << v;
      worst = std::max(worst, (c.Distort(*n) - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_LT(worst, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(BothModels, UndistortRoundTrip, testing::Values(Pinhole8(), Fisheye()));

TEST(CameraModel, JacobianMatchesFiniteChange) {
  for (const CameraModel& c : {Pinhole8(), Fisheye()}) {
    const Eigen::Vector2d n(0.21, -0.13);
    const Eigen::Matrix2d j = c.DistortJacobian(n);
    const Eigen::Vector2d dn(1e-4, -2e-4);
    const Eigen::Vector2d predicted = c.Distort(n) + j * dn;
    EXPECT_LT((predicted - c.Distort(n + dn)).norm(), 1e-4);
  }
}

TEST(CameraModel, CheckRejectsBadFields) {
  CameraModel c = Pinhole8();
  std::string why;
  EXPECT_TRUE(c.Check(&why));
  c.distortion.resize(6);
  EXPECT_FALSE(c.Check(&why));
  EXPECT_NE(why.find("0, 4, 5 or 8"), std::string::npos);
  c = Fisheye();
  c.fx = 0;
  EXPECT_FALSE(c.Check(&why));
  EXPECT_FALSE(c.Project({0, 0, -1}));
}

TEST(Pose, RvecRoundTripAndPlaneIntersection) {
  const Isometry3 t = FromRvecTvec(cv::Vec3d(0.3, -0.2, 1.1), cv::Vec3d(1, 2, 3));
  cv::Vec3d r, tv;
  ToRvecTvec(t, &r, &tv);
  EXPECT_NEAR(r[0], 0.3, 1e-12);
  EXPECT_NEAR(r[2], 1.1, 1e-12);
  EXPECT_NEAR(tv[1], 2, 1e-12);
  const auto hit = IntersectHorizontalPlane({{1, 1, 3}, {0.5, 0, -1}}, 0.5);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->x(), 2.25, 1e-12);
  EXPECT_NEAR(hit->z(), 0.5, 1e-12);
  EXPECT_FALSE(IntersectHorizontalPlane({{1, 1, 3}, {0.5, 0, 1}}, 0.5));
  EXPECT_NEAR(WrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(-M_PI / 2 - 4 * M_PI), -M_PI / 2, 1e-12);
}

}  // namespace
}  // namespace birdseye::geometry

#include "core/geometry/polyline.h"

namespace birdseye::geometry {
namespace {
TEST(Polyline, DistanceSignAndArcLength) {
  const std::vector<Eigen::Vector2d> l = {{0, 0}, {2, 0}, {2, 2}};
  auto p = ProjectOntoPolyline({1, 0.3}, l);
  EXPECT_NEAR(p.distance, 0.3, 1e-12);
  EXPECT_NEAR(p.signed_offset, 0.3, 1e-12);  // left of +x
  EXPECT_NEAR(p.along, 1.0, 1e-12);
  p = ProjectOntoPolyline({2.5, 1.5}, l);
  EXPECT_NEAR(p.signed_offset, -0.5, 1e-12);  // right of +y
  EXPECT_NEAR(p.along, 3.5, 1e-12);
  EXPECT_EQ(p.segment, 1u);
  EXPECT_NEAR(ProjectOntoPolyline({-3, 4}, l).distance, 5.0, 1e-12);
}
}  // namespace
}  // namespace birdseye::geometry
