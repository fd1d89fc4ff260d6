#pragma once
// Picks intrinsics views from a live stream of board detections: a view is kept only when the
// board is found, held still (the same corners on two consecutive frames) and adds something
// (image cells no kept view covers yet, or a board tilt no kept view has). Pure: the caller feeds
// one detection per frame and gets a verdict with its reason; no clock, no I/O.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/intrinsics.h"

namespace birdseye::calib {

struct ViewSelectorOptions {
  int grid_cols = 8;        // --cell-grid COLSxROWS: image cells across
  int grid_rows = 6;        // image cells down
  double still_px = 1.0;    // --still-px: RMS corner motion between consecutive frames under which the board is still, px
  int count = 30;           // --count: views to keep before done()
  double rough_fov_deg = 60;  // horizontal field of view of the rough pinhole camera that estimates the board's tilt, degrees
  double tilt_deg = 15;     // boards tilted less than this are "flat"; more, binned by tilt direction (4 bins), degrees
  double steep_deg = 30;    // tilted more than this are "steep" (another 4 direction bins), degrees
  // Accepted: grid 1..64 x 1..64 cells, still_px (0, 20], count 3..10000, rough_fov_deg
  // [10, 170], 0 < tilt_deg < steep_deg < 80. False with *why naming the flag (--cell-grid,
  // --still-px, --count) or the field.
  bool Check(std::string* why) const;
};

// Parses "8x6" (cols x rows of the coverage grid); false with *why otherwise.
bool ParseCellGrid(const std::string& text, int* cols, int* rows, std::string* why);

// The outcome of one frame.
struct ViewVerdict {
  enum class Kind { kKept, kNoBoard, kMoving, kNothingNew, kDone } kind = Kind::kNoBoard;
  std::string reason;       // for the terminal: "kept: 5 new cells, new tilt steep-left", "moving (3.2 px)", ...
  int new_cells = 0;        // cells this view covers that no kept view did
  int tilt_bin = -1;        // the view's tilt bin (see TiltBinName), -1 without a board
  bool new_tilt = false;    // no kept view had this tilt bin
  double motion_px = -1;    // RMS corner motion against the previous frame, px (-1: no previous board)
  bool keep() const { return kind == Kind::kKept; }
};

// The board's tilt against the camera's optical axis from its corners (object points on the
// board plane z = 0) through a homography and a pinhole camera with its principal point at the
// image centre: tilt_deg the angle between the board's normal and the axis, direction_deg where
// the normal (pointing away from the camera) leans in the image, atan2(y, x) with x right and y
// down, degrees. Lens distortion is ignored (a few degrees on a wide lens: enough for bins).
// nullopt when fewer than 4 corners or the homography is degenerate.
struct BoardTilt {
  double tilt_deg = 0;
  double direction_deg = 0;
};
std::optional<BoardTilt> EstimateTilt(const ViewCorners& view, cv::Size image_size, const ViewSelectorOptions& options);

// The tilt's bin: 0 flat (under options.tilt_deg), 1..4 leaning right, down, left, up (the
// side of the board farther from the camera), 5..8 the same over options.steep_deg. -1 without
// an estimate.
int TiltBin(const ViewCorners& view, cv::Size image_size, const ViewSelectorOptions& options);
int TiltBin(const BoardTilt& tilt, const ViewSelectorOptions& options);
// "flat", "right", "down", "left", "up", "steep-right", ... for bins 0..8.
std::string TiltBinName(int bin);
inline constexpr int kTiltBins = 9;

// Decides keep/skip per frame and keeps the coverage. Not thread-safe; plain value.
class ViewSelector {
 public:
  // Aborts on options that fail Check(): callers check them at start-up.
  ViewSelector(const ViewSelectorOptions& options, cv::Size image_size);

  // One frame's detection (nullopt: no board on it). Kept views update the coverage.
  ViewVerdict Feed(const std::optional<ViewCorners>& detection);

  // Kept views so far.
  int kept() const { return kept_; }
  int cells_covered() const;
  int cells_total() const { return options_.grid_cols * options_.grid_rows; }
  // Distinct tilt bins of the kept views (of kTiltBins).
  int tilt_bins_covered() const;
  // Every cell covered and a tilted view in each of the 4 directions.
  bool full_coverage() const;
  // --count views kept, or full coverage.
  bool done() const { return kept_ >= options_.count || full_coverage(); }
  // Row-major cells, true when covered.
  const std::vector<bool>& cells() const { return cells_; }
  const std::vector<bool>& tilts() const { return tilts_; }

  // The coverage for a terminal: a header line ("views 7/30, cells 31/48, tilts 4/9 (need: ...)")
  // then one line per grid row, '#' covered, '.' still needed, cells under `current` (the board
  // on the latest frame, if any) as 'o' when not yet covered.
  std::string CoverageText(const std::optional<ViewCorners>& current = std::nullopt) const;

 private:
  std::vector<int> CellsOf(const ViewCorners& view) const;

  ViewSelectorOptions options_;
  cv::Size size_;
  std::vector<bool> cells_;
  std::vector<bool> tilts_;
  int kept_ = 0;
  std::optional<ViewCorners> previous_;
};

}  // namespace birdseye::calib
