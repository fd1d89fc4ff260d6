#pragma once
// Rigid transforms and rays. A transform named target_from_source maps points in the source
// frame to the target frame: p_in_target = target_from_source * p_in_source.
#include <optional>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace birdseye::geometry {

using Isometry3 = Eigen::Isometry3d;

// From OpenCV's rvec (axis-angle, radians) and tvec (metres), as solvePnP returns them
// (camera_from_object).
Isometry3 FromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec);
// The inverse of FromRvecTvec.
void ToRvecTvec(const Isometry3& t, cv::Vec3d* rvec, cv::Vec3d* tvec);

// A ray in some frame: origin and a direction (not necessarily unit).
struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;
};

// The point where the ray meets the horizontal plane z = plane_z, in front of the origin;
// nullopt when the ray is parallel to it or points away.
std::optional<Eigen::Vector3d> IntersectHorizontalPlane(const Ray& ray, double plane_z);

// Wraps an angle to (-pi, pi], radians.
double WrapAngle(double a);

}  // namespace birdseye::geometry
