#pragma once
// Camera lens models: pinhole with OpenCV's radial-tangential (5, 8) coefficients, and fisheye
// (equidistant, 4 coefficients, OpenCV's cv::fisheye). Pixels use OpenCV's convention: the
// centre of the top-left pixel is (0, 0). The camera frame is OpenCV's: x right, y down, z
// forward. "Normalized" points are (x/z, y/z) of an undistorted ray.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace birdseye::geometry {

enum class LensModel { kPinhole, kFisheye };

// "pinhole" or "fisheye".
std::string ToString(LensModel model);
// Parses "pinhole" (also "plumb_bob", "rational_polynomial", "radtan") or "fisheye" (also
// "equidistant", "kannala_brandt"); nullopt otherwise.
std::optional<LensModel> ParseLensModel(const std::string& name);

// The ranges CameraModel::Check accepts.
inline constexpr int kMaxImageSide = 16384;      // image width and height, px
inline constexpr double kMaxFocal = 1e6;         // fx, fy, px
inline constexpr double kMaxDistortion = 1000;   // |coefficient|, OpenCV order

// Intrinsics and distortion of one camera. A plain value type; thread-compatible.
struct CameraModel {
  LensModel model = LensModel::kPinhole;
  int width = 0;   // image size, pixels
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
  // Pinhole: k1 k2 p1 p2 [k3 [k4 k5 k6]] (OpenCV order; 4, 5 or 8 values, or empty).
  // Fisheye: k1 k2 k3 k4.
  std::vector<double> distortion;
  // Rolling shutter: from the start of the first row's exposure to the start of the last row's,
  // s (0: a global shutter). Row r starts r / (height - 1) x readout_time_s after row 0.
  double readout_time_s = 0;

  // True when the fields are usable: image 1..kMaxImageSide px a side, fx and fy in
  // (0, kMaxFocal] px, the principal point within [-width, 2 width] x [-height, 2 height] px,
  // a distortion count the model takes, each coefficient within +-kMaxDistortion; otherwise
  // false with the reason in *why.
  bool Check(std::string* why = nullptr) const;

  // Normalized undistorted point -> distorted pixel.
  Eigen::Vector2d Distort(const Eigen::Vector2d& normalized) const;
  // Distorted pixel -> normalized undistorted point, by Newton iteration to 1e-10 px. nullopt
  // when the iteration does not converge (far outside the model's valid field). `start`, when
  // given, is a nearby solution to start from (a neighbouring point's), which saves iterations.
  std::optional<Eigen::Vector2d> Undistort(const Eigen::Vector2d& pixel,
                                           const Eigen::Vector2d* start = nullptr) const;
  // Point in the camera frame -> pixel; nullopt when it is not in front of the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_in_camera) const;
  // 2x2 Jacobian of Distort at a normalized point, d(pixel)/d(normalized).
  Eigen::Matrix2d DistortJacobian(const Eigen::Vector2d& normalized) const;

  // OpenCV forms: 3x3 CV_64F camera matrix, 1xN CV_64F distortion.
  cv::Mat CameraMatrix() const;
  cv::Mat DistCoeffs() const;
  // Builds a model from OpenCV forms; the model kind must be given.
  static CameraModel FromOpenCv(LensModel model, const cv::Mat& camera_matrix,
                                const cv::Mat& dist_coeffs, int width, int height);
};

}  // namespace birdseye::geometry
