#include "core/geometry/pose.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

namespace birdseye::geometry {

Isometry3 FromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Isometry3 t = Isometry3::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.linear()(i, j) = r.at<double>(i, j);
    t.translation()[i] = tvec[i];
  }
  return t;
}

void ToRvecTvec(const Isometry3& t, cv::Vec3d* rvec, cv::Vec3d* tvec) {
  cv::Mat r(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = t.linear()(i, j);
    (*tvec)[i] = t.translation()[i];
  }
  cv::Rodrigues(r, *rvec);
}

std::optional<Eigen::Vector3d> IntersectHorizontalPlane(const Ray& ray, double plane_z) {
  if (std::abs(ray.direction.z()) < 1e-12) return std::nullopt;
  const double s = (plane_z - ray.origin.z()) / ray.direction.z();
  if (!(s > 0)) return std::nullopt;
  return ray.origin + s * ray.direction;
}

double WrapAngle(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a <= 0) a += 2 * M_PI;
  return a - M_PI;
}

}  // namespace birdseye::geometry
