#pragma once
// `birdseye-calib capture`: intrinsics views picked live from a node's camera. Frames come from
// a FrameGrabber (the node's --serve socket through remote::CameraClient, or a test's frames),
// each is searched for the board with DetectBoard (as `intrinsics` does), a ViewSelector keeps
// the found, still and new ones as lossless PNGs DIR/view_NNN.png, and a coverage grid shows
// which image cells still need the board.
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/intrinsics.h"
#include "calib/view_selector.h"

namespace birdseye::calib {

struct CaptureOptions {
  std::string node;                          // --node: the node's camera service, tcp://HOST:5560 (birdseye-node --serve)
  std::string out;                           // --out: folder for view_NNN.png (made when missing; must hold no view_*.png yet)
  std::string board = "chessboard";          // --board: chessboard or charuco
  std::string dictionary = "DICT_6X6_250";   // --dictionary: ChArUco ArUco dictionary (name or id)
  BoardOptions board_geometry;               // --cols, --rows, --square (m), --marker (m)
  std::string cell_grid = "8x6";             // --cell-grid: coverage grid, COLSxROWS image cells
  ViewSelectorOptions select;                // --count, --still-px; the grid from cell_grid
  double timeout_s = 5;                      // --timeout: give up when the node sends no frame for this long, s
  // False with *why naming the option as typed (--node, --count, ...) and its accepted range.
  bool Check(std::string* why) const;
};

// The options on one line, "node=... out=... board=...", names as the flags without dashes.
std::string ToString(const CaptureOptions& options);

// The selector options with the grid of --cell-grid. Call after Check.
ViewSelectorOptions SelectorFor(const CaptureOptions& options);

// One frame from the camera: 8-bit grey, and its sequence number on the node.
struct GrabbedFrame {
  cv::Mat gray;
  uint64_t seq = 0;
};
// Returns a frame newer than after_seq, or nullopt with *why (the node unreachable or silent for
// the timeout, a bad reply).
using FrameGrabber = std::function<std::optional<GrabbedFrame>(uint64_t after_seq, std::string* why)>;

struct CaptureResult {
  std::vector<std::string> files;  // the views written, in order
  std::vector<uint64_t> seqs;      // the node's sequence number of each view written
  int frames = 0;                  // frames looked at
  bool done = false;               // --count or full coverage reached
  std::string coverage;            // the final coverage text
};

// Grabs frames until the selector is done, writing kept views into options.out. Progress goes to
// `progress`: with ansi, a status line and the grid redrawn in place every frame; without, one
// line per kept view and the grid after it. `keep_going` (checked per frame; may be empty) stops
// early; a failed grab once it returns false ends the loop instead of throwing. Each view is
// written whole (to a .part file, then renamed). Throws util::ConfigError naming --node and the endpoint when a grab fails (after the
// grabber's timeout) and --out when a view cannot be written.
CaptureResult CaptureViews(const CaptureOptions& options, const FrameGrabber& grab, std::FILE* progress, bool ansi,
                           const std::function<bool()>& keep_going = {});

// The command to run next on the views: "birdseye-calib intrinsics --images DIR --board ...".
std::string IntrinsicsCommand(const CaptureOptions& options);

// Runs `capture` against options.node (remote::CameraClient): 0 when enough views were kept,
// and 0 after Ctrl-C or SIGTERM (it stops between frames, keeps the views written so far and
// prints the coverage and how many views there are). Throws util::ConfigError / std::invalid_argument naming the option or the endpoint.
int RunCapture(const CaptureOptions& options);

}  // namespace birdseye::calib
