#pragma once
// Camera intrinsics from views of a chessboard or a ChArUco board: board detection per view,
// calibration (pinhole 5 coefficients, or fisheye 4), per-view errors, outlier views dropped,
// and image coverage.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry/camera_model.h"

namespace birdseye::calib {

// The calibration board: its kind and geometry.
struct BoardOptions {
  enum class Kind { kChessboard, kCharuco } kind = Kind::kChessboard;  // the pattern printed
  int cols = 9;           // chessboard: inner corners across; ChArUco: squares across
  int rows = 6;           // chessboard: inner corners down;   ChArUco: squares down
  double square = 0.04;   // m
  double marker = 0.02;   // ChArUco marker edge, m
  int dictionary = 10;    // ChArUco cv::aruco dictionary id (10: DICT_6X6_250)
  // False with *why naming the field out of range (cols, rows, square, marker, dictionary).
  bool Check(std::string* why) const;
};

// Parses "DICT_6X6_250" style names (or a number) to a cv::aruco dictionary id.
std::optional<int> ParseDictionary(const std::string& name);

// The board corners found on one view, image points in OpenCV's pixel convention.
struct ViewCorners {
  std::string name;
  std::vector<cv::Point2f> image;
  std::vector<cv::Point3f> object;  // board frame, m
};

// Finds the board; nullopt with *why (no board found, too few corners) otherwise.
std::optional<ViewCorners> DetectBoard(const cv::Mat& gray, const BoardOptions& board, std::string* why);

struct IntrinsicsResult {
  geometry::CameraModel camera;
  double rms_px = 0;                                        // over the views used
  std::vector<std::pair<std::string, double>> view_rms_px;  // per view used
  std::vector<std::pair<std::string, std::string>> rejected;  // view, why
  int uncovered_cells = 0;                                  // of a 4x4 grid over the image
  std::string uncovered;                                    // which cells, for the warning
};

// Calibrates from the views; views whose RMS is an outlier (over 3x the median and 1 px) are
// dropped and named in `rejected`. nullopt with *why when fewer than 3 views remain or OpenCV
// fails.
std::optional<IntrinsicsResult> CalibrateIntrinsics(const std::vector<ViewCorners>& views, cv::Size image_size,
                                                    geometry::LensModel model, std::string* why);

}  // namespace birdseye::calib
