#include "core/vision/tag_mapper.h"

#include "core/util/config_error.h"
#include <cmath>

#include <Eigen/Dense>

#include "core/geometry/pose.h"

namespace birdseye::vision {

bool MapperOptions::Check(std::string* why) const {
  if (corner_sigma_px >= 0 && corner_sigma_px <= 10) return true;
  if (why) *why = "--corner-sigma: expected 0..10 px, got " + util::FormatNumber(corner_sigma_px);
  return false;
}

std::string ToString(MappingMode mode) {
  return mode == MappingMode::kFloorHomography ? "homography" : "ray";
}

std::optional<MappingMode> ParseMappingMode(const std::string& name) {
  if (name == "ray") return MappingMode::kRayPlane;
  if (name == "homography") return MappingMode::kFloorHomography;
  return std::nullopt;
}

void SquarePose(const std::array<Eigen::Vector3d, 4>& c, double* x, double* y, double* yaw) {
  const Eigen::Vector3d centre = (c[0] + c[1] + c[2] + c[3]) / 4;
  const Eigen::Vector3d x_dir = (c[1] - c[0]) + (c[2] - c[3]);
  const Eigen::Vector3d y_dir = (c[3] - c[0]) + (c[2] - c[1]);
  // y_dir turned -90 degrees points along x too; the sum averages both edge directions.
  const Eigen::Vector2d v(x_dir.x() + y_dir.y(), x_dir.y() - y_dir.x());
  *x = centre.x();
  *y = centre.y();
  *yaw = std::atan2(v.y(), v.x());
}

namespace {

std::optional<std::array<Eigen::Vector3d, 4>> Corners(const Zone& zone,
                                                      const std::array<Eigen::Vector2d, 4>& n,
                                                      double height, MappingMode mode) {
  std::array<Eigen::Vector3d, 4> out;
  for (int k = 0; k < 4; ++k) {
    if (mode == MappingMode::kFloorHomography) {
      if (!zone.polygon_from_image) return std::nullopt;
      const Eigen::Vector3d px(zone.camera.fx * n[k].x() + zone.camera.cx,
                               zone.camera.fy * n[k].y() + zone.camera.cy, 1);
      const Eigen::Vector3d q = *zone.polygon_from_image * px;
      if (std::abs(q.z()) < 1e-12) return std::nullopt;
      out[k] = Eigen::Vector3d(q.x() / q.z(), q.y() / q.z(), 0);
      continue;
    }
    const geometry::Ray ray{zone.polygon_from_camera.translation(),
                            zone.polygon_from_camera.linear() * Eigen::Vector3d(n[k].x(), n[k].y(), 1)};
    const auto hit = geometry::IntersectHorizontalPlane(ray, height);
    if (!hit) return std::nullopt;
    out[k] = *hit;
  }
  return out;
}

Eigen::Vector3d PoseVector(const std::array<Eigen::Vector3d, 4>& c) {
  Eigen::Vector3d p;
  SquarePose(c, &p[0], &p[1], &p[2]);
  return p;
}

}  // namespace

std::optional<TagPose> MapRobotTag(const Zone& zone, const std::array<Eigen::Vector2d, 4>& n,
                                   double height, const MapperOptions& options) {
  const auto corners = Corners(zone, n, height, options.mode);
  if (!corners) return std::nullopt;
  TagPose pose;
  pose.corners_in_polygon = *corners;
  pose.height = options.mode == MappingMode::kFloorHomography ? 0.0 : height;
  const Eigen::Vector3d p = PoseVector(*corners);
  pose.x = p[0];
  pose.y = p[1];
  pose.yaw = p[2];
  // Covariance: J (d pose / d raw pixel corners) sigma^2 J^T. d normalized / d pixel is the
  // inverse of the lens Jacobian at each corner.
  Eigen::Matrix<double, 3, 8> j;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Matrix2d dn_dpx = zone.camera.DistortJacobian(n[k]).inverse();
    for (int axis = 0; axis < 2; ++axis) {
      const double h = 1e-6;
      auto plus = n, minus = n;
      plus[k][axis] += h;
      minus[k][axis] -= h;
      const auto cp = Corners(zone, plus, height, options.mode), cm = Corners(zone, minus, height, options.mode);
      if (!cp || !cm) return std::nullopt;
      Eigen::Vector3d d = (PoseVector(*cp) - PoseVector(*cm)) / (2 * h);
      d[2] = geometry::WrapAngle(d[2] * 2 * h) / (2 * h);
      // Column for normalized axis; combine into pixel columns below.
      j.col(2 * k + axis) = d;
    }
    j.block<3, 2>(0, 2 * k) = j.block<3, 2>(0, 2 * k) * dn_dpx;
  }
  const Eigen::Matrix3d cov = options.corner_sigma_px * options.corner_sigma_px * j * j.transpose();
  pose.cov_xy = cov.topLeftCorner<2, 2>();
  pose.yaw_var = cov(2, 2);
  return pose;
}

}  // namespace birdseye::vision
