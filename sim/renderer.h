#pragma once
// The exact scene renderer. Every pixel is integrated over its area (S x S supersamples, a box
// filter) by casting each sample's ray through the same lens model the pipeline uses, into an
// analytic scene: the floor plane with its texture and tags on white paper, robots as upright
// cylinders whose white top carries their tag. Then optional Gaussian blur, Gaussian noise, and
// 8-bit quantisation. No image warping, so nothing but the lens model itself decides where an
// edge lands.
//
// Real cameras (every effect off by default, which renders the ideal images bit for bit):
// a rolling shutter (the camera's readout_time_s: row r is exposed from frame time + r /
// (height - 1) x readout, each row rendered with the robots where they are at its own time,
// exactly), motion blur (each row averaged over exposure_samples instants across its exposure),
// then in Finish vignetting, defocus, the existing blur, gain-dependent noise, 8-bit
// quantisation and JPEG. Robots' tags can be printed at the wrong scale, sit higher or lower and
// tilt; floor tags can lie away from their surveyed positions.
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
  // Real-camera effects (scene/world file keys in brackets; 0 or 1 below is off).
  double exposure_s = 0;         // exposure time of every row, s (exposure); 0: an instant
  int exposure_samples = 0;      // instants averaged over each row's exposure (exposure_samples), 1..256; 0: auto, enough that the fastest tag corner moves <= 0.1 px between two
  int jpeg_quality = 0;          // JPEG-compress the final frame at this quality (jpeg_quality), 1..100; 0: lossless
  double gain = 0;               // analogue gain (gain), 1..64: noise sigma^2 = (gain x read_noise)^2 + gain x level x 255 / full_well, grey levels; 0: no gain noise
  double read_noise = 0.7;       // read noise at gain 1, grey levels (read_noise)
  double full_well = 4500;       // electrons at grey level 255 at gain 1 (full_well): sets the shot noise
  double defocus_px = 0;         // defocus: a uniform disc PSF of this radius, px (defocus_px); 0: in focus
  double vignetting = 0;         // cos^4 falloff strength (vignetting), 0..1: brightness x (1 - vignetting x (1 - cos^4 of the ray's angle)); 1: pure cos^4
  double tag_scale = 1;          // robots' tags printed at this factor of the field file's size (tag_scale), 0.5..2
  double tag_height_error = 0;   // robots' tags this much higher (negative: lower) than the field file says, m (tag_height_error)
  double tag_tilt_deg = 0;       // robots' tags turned about their own x axis (their +y edge up), degrees (tag_tilt_deg)
  uint32_t survey_seed = 1;      // seed of the survey error: one floor for every camera of a world (MakeZoneScene: the scene's seed; CameraScene: the world's)
  double survey_sigma = 0;       // floor tags drawn displaced from the field file's positions by a seeded normal error of this sigma per axis, m (survey_sigma); the layout handed to the pipeline keeps the nominal ones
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

// The same with a shader that also gets the image row (v) it shades for: rows differ in time on
// a rolling shutter.
using RowShader = std::function<double(int row, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir)>;
void IntegrateRows(const RayMap& rays, const geometry::Isometry3& scene_from_camera, const RowShader& shade,
                   int supersample, cv::Rect roi, cv::Mat* image);

// Vignetting, defocus, blur, noise (fixed and gain-dependent), 8-bit quantisation and JPEG of a
// CV_32F rendering into CV_8U. `rays` gives the ray angle for vignetting (may be null when
// options.vignetting is 0).
cv::Mat Finish(const cv::Mat& radiance, const RenderOptions& options, uint64_t frame_index, const RayMap* rays = nullptr);

// The robots as a function of time, s (the same clock as Render's t_s).
using RobotsOverTime = std::function<std::vector<RobotState>(double t_s)>;

// Renders frames of one zone: the static floor once, robots per frame.
class ZoneRenderer {
 public:
  ZoneRenderer(const geometry::CameraModel& camera, const geometry::Isometry3& polygon_from_camera,
               const field::FieldLayout& layout, const RenderOptions& options);
  // One 8-bit frame with the robots at the given poses (robots not in the layout are skipped),
  // standing still.
  cv::Mat Render(const std::vector<RobotState>& robots, uint64_t frame_index) const;
  // One 8-bit frame whose row 0 starts its exposure at t_s (the timing contract): row r sees the
  // robots over [t_s + r / (height - 1) x camera.readout_time_s, that + options.exposure_s].
  cv::Mat Render(const RobotsOverTime& robots, double t_s, uint64_t frame_index) const;
  // The instants averaged over a row's exposure for these robots at t_s (options'
  // exposure_samples, or the automatic count); 1 without an exposure time.
  int ExposureSamples(const RobotsOverTime& robots, double t_s) const;
  // The layout as drawn: robots' tags scaled and raised, floor tags displaced by the survey error.
  const field::FieldLayout& drawn_layout() const { return layout_; }
  // Robot body radius used for a layout robot: its radius, or enough to carry its tag.
  static double BodyRadius(const field::Robot& robot);

 private:
  double ShadeFloor(double x, double y) const;
  double Shade(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
               const std::vector<RobotState>& robots) const;
  // Image bounding box of a robot's body at a pose; empty when it is not in front of the camera.
  cv::Rect RobotBox(const field::Robot& robot, const RobotState& state) const;

  geometry::CameraModel camera_;
  geometry::Isometry3 polygon_from_camera_;
  field::FieldLayout layout_;  // as drawn (drawn_layout)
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
