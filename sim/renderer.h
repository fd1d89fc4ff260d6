#pragma once
// The exact scene renderer. Every pixel is integrated over its area (S x S supersamples, a box
// filter) by casting each sample's ray through the same lens model the pipeline uses, into an
// analytic scene: the floor plane with its texture and tags on white paper, robots as upright
// cylinders whose white top carries their tag. Then optional Gaussian blur, Gaussian noise, and
// 8-bit quantisation. No image warping, so nothing but the lens model itself decides where an
// edge lands.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/field/field_layout.h"
#include "core/geometry/camera_model.h"
#include "core/geometry/pose.h"

namespace birdseye::sim {

struct RenderOptions {
  int supersample = 4;        // samples per pixel along each axis
  double blur_sigma_px = 0;   // Gaussian blur after integration, px (0: none)
  double noise_sigma = 0;     // Gaussian noise, grey levels (0: none)
  uint32_t seed = 1;          // noise seed; frame k uses seed and k
  double black = 25;          // grey level of tag black
  double white = 230;         // grey level of tag white and paper
  // False with *why naming the option as birdseye-sim's flag and the scene file's key.
  bool Check(std::string* why) const;
};

// Pose of one robot in the field layout's convention: the tag centre projected to the floor and
// the yaw of the tag's x axis.
struct RobotState {
  std::string name;
  double x = 0, y = 0, yaw = 0;
};

// Undistorted rays at every pixel corner, exact (Newton to 1e-10 px); samples inside a pixel are
// interpolated bilinearly between its corners (error far below 1e-4 px for real lenses).
class RayMap {
 public:
  explicit RayMap(const geometry::CameraModel& camera);
  // Normalized ray at a pixel position (OpenCV convention); false when outside the lens' field.
  bool At(double u, double v, Eigen::Vector2d* normalized) const;
  const geometry::CameraModel& camera() const { return camera_; }

 private:
  geometry::CameraModel camera_;
  int w_, h_;
  std::vector<Eigen::Vector2f> rays_;  // (w+1) x (h+1)
  std::vector<uint8_t> valid_;
};

// Shades one ray (origin and direction in the scene frame) into a grey level in [0, 255].
using Shader = std::function<double(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir)>;

// Integrates `shade` over each pixel of the rectangle `roi` (whole image when empty) into a
// CV_32F image (of the camera's size) in place. scene_from_camera places the rays. Parallel.
void Integrate(const RayMap& rays, const geometry::Isometry3& scene_from_camera, const Shader& shade,
               int supersample, cv::Rect roi, cv::Mat* image);

// Blur, noise and quantise a CV_32F rendering into CV_8U.
cv::Mat Finish(const cv::Mat& radiance, const RenderOptions& options, uint64_t frame_index);

// Renders frames of one zone: the static floor once, robots per frame.
class ZoneRenderer {
 public:
  ZoneRenderer(const geometry::CameraModel& camera, const geometry::Isometry3& polygon_from_camera,
               const field::FieldLayout& layout, const RenderOptions& options);
  // One 8-bit frame with the robots at the given poses (robots not in the layout are skipped).
  cv::Mat Render(const std::vector<RobotState>& robots, uint64_t frame_index) const;
  // Robot body radius used for a layout robot: its radius, or enough to carry its tag.
  static double BodyRadius(const field::Robot& robot);

 private:
  double ShadeFloor(double x, double y) const;
  double Shade(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
               const std::vector<RobotState>& robots) const;

  geometry::CameraModel camera_;
  geometry::Isometry3 polygon_from_camera_;
  field::FieldLayout layout_;
  RenderOptions options_;
  RayMap rays_;
  std::vector<cv::Mat> floor_patterns_;  // per floor tag
  std::vector<cv::Mat> robot_patterns_;  // per layout robot
  cv::Mat background_;                   // CV_32F floor without robots
};

// A calibration board. Chessboard: cols x rows inner corners; ChArUco: cols x rows squares.
struct BoardSpec {
  enum class Kind { kChessboard, kCharuco } kind = Kind::kChessboard;
  int cols = 9, rows = 6;
  double square = 0.04;  // m
  double marker = 0.02;  // ChArUco marker edge, m
  int dictionary = 10;   // ChArUco: cv::aruco predefined dictionary id (10: DICT_6X6_250)
};

// Renders a view of a board whose frame (origin at the board's first corner, z into the board,
// as OpenCV's calibration object points) is placed by camera_from_board.
cv::Mat RenderBoardView(const RayMap& rays, const geometry::Isometry3& camera_from_board,
                        const BoardSpec& board, const RenderOptions& options, uint64_t frame_index);

}  // namespace birdseye::sim
