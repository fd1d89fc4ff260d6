#pragma once
// Each detection's own capture instant under the timing contract (see Frame): a frame's
// t_capture_ns is the start of row 0's exposure; with a rolling shutter row r starts
// r / (rows - 1) x readout time later, and the middle of its exposure is exposure / 2 after that.
// A tag is stamped at its centre's row:
//   t = frame t_capture_ns + centre row / (rows - 1) x readout + exposure / 2.
// Pure functions; thread-safe.
#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "core/geometry/camera_model.h"

namespace birdseye::pipeline {

// Where the readout and exposure of a frame come from.
struct CaptureTimingOptions {
  // --readout-time: rolling-shutter readout (start of the first row's exposure to the start of
  // the last row's), s, 0..1 (0: a global shutter); -1: the zone camera's readout_time.
  double readout_time_s = -1;
  // --exposure-time: the exposure assumed when a frame brings none (Frame::exposure_s 0), s,
  // 0..1 (0: not known, no exposure / 2 term).
  double exposure_time_s = 0;
  // False with *why naming --readout-time or --exposure-time and the range when out of it.
  bool Check(std::string* why = nullptr) const;
};

// The readout and exposure one frame is stamped with.
struct FrameTiming {
  int rows = 0;            // image height, px
  double readout_s = 0;    // s: the options' when >= 0, else the camera's readout_time_s
  double exposure_s = 0;   // s: the frame's when > 0, else the options' exposure_time_s
};
FrameTiming TimingOf(const CaptureTimingOptions& options, const geometry::CameraModel& camera, double frame_exposure_s);

// The raw-pixel row (OpenCV convention, row 0 at the top) of a tag's centre: where the diagonals
// of its corners (libapriltag's order: 0-2 and 1-3) cross; the corners' mean row when the
// diagonals are parallel.
double TagCentreRow(const std::array<Eigen::Vector2d, 4>& corners_px);

// The capture instant (ns, the frame's clock) of what row `row` (px, clamped to 0..rows - 1)
// saw: frame_t_capture_ns + row / (rows - 1) x readout + exposure / 2, rounded to the ns.
int64_t RowInstantNs(int64_t frame_t_capture_ns, double row, const FrameTiming& timing);

}  // namespace birdseye::pipeline
