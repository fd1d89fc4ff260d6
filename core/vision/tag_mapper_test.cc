#include "core/vision/tag_mapper.h"

#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/field/field_layout.h"

namespace birdseye::vision {
namespace {

Zone MakeZone(geometry::LensModel model) {
  Zone z;
  auto& c = z.camera;
  c.model = model;
  c.width = 1280;
  c.height = 720;
  c.fx = c.fy = model == geometry::LensModel::kFisheye ? 600 : 900;
  c.cx = 641.5;
  c.cy = 358.25;
  c.distortion = model == geometry::LensModel::kFisheye ? std::vector<double>{0.02, -0.005, 0.001, 0}
                                                        : std::vector<double>{-0.12, 0.03, 0.0004, -0.0003, 0.0};
  Eigen::Matrix3d nadir;
  nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  z.polygon_from_camera.linear() = Eigen::AngleAxisd(0.06, Eigen::Vector3d(1, 0.4, 0).normalized()).toRotationMatrix() * nadir;
  z.polygon_from_camera.translation() = Eigen::Vector3d(2.0, 1.5, 2.2);
  return z;
}

// Exact normalized corners of a tag of `size` at (x, y, height) with `yaw`.
std::array<Eigen::Vector2d, 4> Project(const Zone& z, double x, double y, double yaw, double height, double size) {
  std::array<Eigen::Vector2d, 4> n;
  const auto corners = field::TagCornersInTag(size);
  const auto camera_from_polygon = z.polygon_from_camera.inverse();
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p = Eigen::Vector3d(x, y, height) + Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * corners[k];
    const Eigen::Vector3d c = camera_from_polygon * p;
    n[k] = Eigen::Vector2d(c.x() / c.z(), c.y() / c.z());
  }
  return n;
}

class MapperBothLenses : public testing::TestWithParam<geometry::LensModel> {};

TEST_P(MapperBothLenses, RayPlaneRecoversExactPoseAtAnyHeight) {
  const Zone z = MakeZone(GetParam());
  for (double height : {0.0, 0.08, 0.2}) {
    for (double yaw : {0.0, 1.0, -2.5, 3.1}) {
      const auto pose = MapRobotTag(z, Project(z, 2.3, 1.1, yaw, height, 0.1), height, {});
      ASSERT_TRUE(pose);
      EXPECT_NEAR(pose->x, 2.3, 1e-9);
      EXPECT_NEAR(pose->y, 1.1, 1e-9);
      EXPECT_NEAR(geometry::WrapAngle(pose->yaw - yaw), 0, 1e-9);
      EXPECT_NEAR(pose->corners_in_polygon[0].z(), height, 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Lenses, MapperBothLenses,
                         testing::Values(geometry::LensModel::kPinhole, geometry::LensModel::kFisheye));

TEST(Mapper, FloorHomographyIgnoresHeightAndIsOffByParallax) {
  Zone z = MakeZone(geometry::LensModel::kPinhole);
  // The homography of the floor plane, built from exact projections of four floor points.
  std::vector<Eigen::Vector2d> img, floor = {{1, 1}, {3, 1}, {3, 2}, {1, 2}};
  const auto camera_from_polygon = z.polygon_from_camera.inverse();
  Eigen::MatrixXd a(8, 9);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = camera_from_polygon * Eigen::Vector3d(floor[i].x(), floor[i].y(), 0);
    const double u = z.camera.fx * c.x() / c.z() + z.camera.cx, v = z.camera.fy * c.y() / c.z() + z.camera.cy;
    const double X = floor[i].x(), Y = floor[i].y();
    a.row(2 * i) << u, v, 1, 0, 0, 0, -X * u, -X * v, -X;
    a.row(2 * i + 1) << 0, 0, 0, u, v, 1, -Y * u, -Y * v, -Y;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d hm;
  hm << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8];
  z.polygon_from_image = hm;
  MapperOptions homography;
  homography.mode = MappingMode::kFloorHomography;
  const auto on_floor = MapRobotTag(z, Project(z, 2.5, 1.2, 0.3, 0.0, 0.1), 0.0, homography);
  ASSERT_TRUE(on_floor);
  EXPECT_NEAR(on_floor->x, 2.5, 1e-6);
  EXPECT_NEAR(on_floor->y, 1.2, 1e-6);
  // 12 cm up, 0.5 m off the camera's foot: the homography lands ~ 0.5 * 0.12 / (2.2 - 0.12) further out.
  const auto raised = MapRobotTag(z, Project(z, 2.5, 1.2, 0.3, 0.12, 0.1), 0.12, homography);
  ASSERT_TRUE(raised);
  const double off = std::hypot(raised->x - 2.5, raised->y - 1.2);
  EXPECT_GT(off, 0.02);
  EXPECT_LT(off, 0.06);
  EXPECT_DOUBLE_EQ(raised->height, 0.0);
}

TEST(Mapper, CovarianceMatchesMonteCarloUnderCornerNoise) {
  const Zone z = MakeZone(geometry::LensModel::kPinhole);
  MapperOptions options;
  options.corner_sigma_px = 0.5;
  const auto exact = Project(z, 1.4, 2.0, 0.7, 0.15, 0.1);
  const auto pose = MapRobotTag(z, exact, 0.15, options);
  ASSERT_TRUE(pose);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, options.corner_sigma_px);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    auto noisy = exact;
    for (auto& c : noisy) {
      const Eigen::Vector2d px = z.camera.Distort(c) + Eigen::Vector2d(noise(rng), noise(rng));
      c = *z.camera.Undistort(px);
    }
    const auto p = MapRobotTag(z, noisy, 0.15, options);
    const Eigen::Vector3d d(p->x - pose->x, p->y - pose->y, geometry::WrapAngle(p->yaw - pose->yaw));
    scatter += d * d.transpose() / n;
  }
  EXPECT_NEAR(scatter(0, 0) / pose->cov_xy(0, 0), 1.0, 0.1);
  EXPECT_NEAR(scatter(1, 1) / pose->cov_xy(1, 1), 1.0, 0.1);
  EXPECT_NEAR(scatter(2, 2) / pose->yaw_var, 1.0, 0.1);
  EXPECT_NEAR(scatter(0, 1), pose->cov_xy(0, 1), 0.2 * std::sqrt(pose->cov_xy(0, 0) * pose->cov_xy(1, 1)));
}

TEST(Mapper, ParseModes) {
  EXPECT_EQ(ParseMappingMode("ray"), MappingMode::kRayPlane);
  EXPECT_EQ(ParseMappingMode("homography"), MappingMode::kFloorHomography);
  EXPECT_FALSE(ParseMappingMode("magic"));
  EXPECT_EQ(ToString(MappingMode::kFloorHomography), "homography");
}

}  // namespace
}  // namespace birdseye::vision
