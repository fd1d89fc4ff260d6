#include "core/geometry/camera_model.h"

#include <cmath>

#include <Eigen/Dense>

#include "core/util/config_error.h"

namespace birdseye::geometry {

namespace {
std::string Text(double v) { return util::FormatNumber(v); }
}  // namespace

std::string ToString(LensModel model) {
  return model == LensModel::kFisheye ? "fisheye" : "pinhole";
}

std::optional<LensModel> ParseLensModel(const std::string& name) {
  if (name == "pinhole" || name == "plumb_bob" || name == "rational_polynomial" ||
      name == "radtan") {
    return LensModel::kPinhole;
  }
  if (name == "fisheye" || name == "equidistant" || name == "kannala_brandt") {
    return LensModel::kFisheye;
  }
  return std::nullopt;
}

bool CameraModel::Check(std::string* why) const {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide) {
    return fail("image size must be 1.." + std::to_string(kMaxImageSide) + " px, got " + std::to_string(width) + "x" +
                std::to_string(height));
  }
  if (!(fx > 0 && fx <= kMaxFocal) || !(fy > 0 && fy <= kMaxFocal)) {
    return fail("focal lengths fx, fy must be in (0, " + std::to_string(static_cast<int>(kMaxFocal)) + "] px, got " +
                Text(fx) + ", " + Text(fy));
  }
  if (!(cx >= -width && cx <= 2.0 * width) || !(cy >= -height && cy <= 2.0 * height)) {
    return fail("principal point cx, cy must be finite and within [-width, 2 width] x [-height, 2 height] px, got " + Text(cx) +
                ", " + Text(cy));
  }
  if (!(readout_time_s >= 0 && readout_time_s <= 1)) {
    return fail("readout_time must be 0..1 s (0: global shutter), got " + Text(readout_time_s));
  }
  const size_t n = distortion.size();
  if (model == LensModel::kPinhole && !(n == 0 || n == 4 || n == 5 || n == 8)) {
    return fail("pinhole distortion needs 0, 4, 5 or 8 coefficients, got " + std::to_string(n));
  }
  if (model == LensModel::kFisheye && !(n == 0 || n == 4)) {
    return fail("fisheye distortion needs 4 coefficients, got " + std::to_string(n));
  }
  for (double d : distortion) {
    if (!(std::abs(d) <= kMaxDistortion)) {
      return fail("distortion coefficients must be finite and within +-" + Text(kMaxDistortion) + ", got " + Text(d));
    }
  }
  return true;
}

namespace {
double Coef(const std::vector<double>& d, size_t i) { return i < d.size() ? d[i] : 0.0; }

// Distorted normalized coordinates (before the focal scaling).
Eigen::Vector2d DistortNormalized(const CameraModel& c, const Eigen::Vector2d& n) {
  const auto& d = c.distortion;
  const double x = n.x(), y = n.y();
  if (c.model == LensModel::kFisheye) {
    const double r = std::hypot(x, y);
    if (r < 1e-15) return n;
    const double th = std::atan(r);
    const double t2 = th * th;
    const double thd =
        th * (1 + t2 * (Coef(d, 0) + t2 * (Coef(d, 1) + t2 * (Coef(d, 2) + t2 * Coef(d, 3)))));
    return n * (thd / r);
  }
  const double r2 = x * x + y * y;
  const double k1 = Coef(d, 0), k2 = Coef(d, 1), p1 = Coef(d, 2), p2 = Coef(d, 3);
  const double k3 = Coef(d, 4), k4 = Coef(d, 5), k5 = Coef(d, 6), k6 = Coef(d, 7);
  const double radial =
      (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}
}  // namespace

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d d = DistortNormalized(*this, normalized);
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Matrix2d CameraModel::DistortJacobian(const Eigen::Vector2d& n) const {
  // Central differences: the step is small against any lens's curvature, and the Jacobian is
  // used for iteration and for covariance propagation, not as a result of its own.
  const double h = 1e-7;
  Eigen::Matrix2d j;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d dn = Eigen::Vector2d::Zero();
    dn[k] = h;
    j.col(k) = (Distort(n + dn) - Distort(n - dn)) / (2 * h);
  }
  return j;
}

std::optional<Eigen::Vector2d> CameraModel::Undistort(const Eigen::Vector2d& pixel,
                                                      const Eigen::Vector2d* start) const {
  const Eigen::Vector2d target((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (model == LensModel::kPinhole && distortion.empty()) return target;
  if (model == LensModel::kFisheye) {
    // Radial only: solve theta_d(theta) = |target| for theta, then r = tan(theta).
    const double thd = target.norm();
    if (thd < 1e-15) return target;
    const double d[4] = {Coef(distortion, 0), Coef(distortion, 1), Coef(distortion, 2),
                         Coef(distortion, 3)};
    double th = thd;
    for (int it = 0; it < 50; ++it) {
      const double t2 = th * th;
      const double f = th * (1 + t2 * (d[0] + t2 * (d[1] + t2 * (d[2] + t2 * d[3])))) - thd;
      const double df = 1 + t2 * (3 * d[0] + t2 * (5 * d[1] + t2 * (7 * d[2] + t2 * 9 * d[3])));
      if (df <= 0) return std::nullopt;
      const double step = f / df;
      th -= step;
      if (std::abs(step) < 1e-15) break;
    }
    if (!(th >= 0 && th < M_PI / 2)) return std::nullopt;
    return target * (std::tan(th) / thd);
  }
  // Damped Newton on the full radial-tangential model.
  Eigen::Vector2d n = start ? *start : target;
  Eigen::Vector2d residual = DistortNormalized(*this, n) - target;
  for (int it = 0; it < 100 && residual.norm() * std::max(fx, fy) > 1e-10; ++it) {
    const Eigen::Matrix2d j = DistortJacobian(n) * Eigen::Vector2d(1 / fx, 1 / fy).asDiagonal();
    const Eigen::Vector2d step = j.partialPivLu().solve(residual);
    double scale = 1.0;
    for (int tries = 0; tries < 30; ++tries, scale *= 0.5) {
      const Eigen::Vector2d candidate = n - scale * step;
      const Eigen::Vector2d r = DistortNormalized(*this, candidate) - target;
      if (r.norm() < residual.norm()) {
        n = candidate;
        residual = r;
        break;
      }
    }
    if (scale < 1e-8) break;
  }
  if (!(residual.norm() * std::max(fx, fy) < 1e-6)) return std::nullopt;
  return n;
}

std::optional<Eigen::Vector2d> CameraModel::Project(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0)) return std::nullopt;
  return Distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
}

cv::Mat CameraModel::CameraMatrix() const {
  return (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1);
}

cv::Mat CameraModel::DistCoeffs() const {
  cv::Mat d(1, static_cast<int>(distortion.size()), CV_64F);
  for (size_t i = 0; i < distortion.size(); ++i) d.at<double>(0, static_cast<int>(i)) = distortion[i];
  return d;
}

CameraModel CameraModel::FromOpenCv(LensModel model, const cv::Mat& k, const cv::Mat& dist,
                                    int width, int height) {
  CameraModel c;
  c.model = model;
  c.width = width;
  c.height = height;
  cv::Mat k64;
  k.convertTo(k64, CV_64F);
  c.fx = k64.at<double>(0, 0);
  c.fy = k64.at<double>(1, 1);
  c.cx = k64.at<double>(0, 2);
  c.cy = k64.at<double>(1, 2);
  if (dist.empty()) return c;  // no distortion (reshape refuses an empty matrix)
  cv::Mat d64;
  dist.convertTo(d64, CV_64F);
  d64 = d64.reshape(1, 1);
  for (int i = 0; i < d64.cols; ++i) c.distortion.push_back(d64.at<double>(0, i));
  return c;
}

}  // namespace birdseye::geometry
