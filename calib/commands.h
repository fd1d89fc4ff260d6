#pragma once
// birdseye-calib's two commands as functions of their options: `intrinsics` (a camera from a
// folder of board views) and `zone` (a camera's pose in the polygon from one floor image). Each
// Run checks its options, echoes them at info level, reads its files, prints its report on
// stdout and writes its result; calib/main.cc only turns flags into these options.
#include <string>
#include <utility>
#include <vector>

#include "calib/intrinsics.h"
#include "calib/survey.h"
#include "calib/zone_calib.h"

namespace birdseye::calib {

// `birdseye-calib intrinsics`.
struct IntrinsicsOptions {
  std::string images;                     // --images: folder of board views (png, jpg, bmp, tif, pgm)
  std::string out;                        // --out: camera file to write
  std::string board = "chessboard";       // --board: chessboard or charuco
  std::string dictionary = "DICT_6X6_250";  // --dictionary: ChArUco ArUco dictionary (name or id)
  std::string model = "pinhole";          // --model: lens model, pinhole or fisheye
  std::string format = "opencv";          // --format: camera file format, opencv or ros
  BoardOptions board_geometry;            // --cols, --rows, --square (m), --marker (m); kind and dictionary from the names above
  double readout_time_s = 0;              // --readout-time: rolling-shutter readout stored in the camera file, s (0..1; 0: global shutter)
  // False with *why naming the option as typed (--square, ...) and its accepted range.
  bool Check(std::string* why) const;
};

// The board to detect: board_geometry with the kind and dictionary the names select. Call after
// Check (unknown names fall back to the chessboard and to board_geometry.dictionary).
BoardOptions BoardFor(const IntrinsicsOptions& options);

// The board flags `intrinsics` and `capture` share (--board, --dictionary, --cols, --rows,
// --square, --marker): false with *why naming the flag as typed and its accepted range.
bool CheckBoardFlags(const std::string& board, const std::string& dictionary, const BoardOptions& geometry, std::string* why);
// The board those flags select (unknown names fall back as BoardFor does).
BoardOptions BoardFromFlags(const std::string& board, const std::string& dictionary, const BoardOptions& geometry);

// The options on one line, "images=... out=... board=...", names as the flags without dashes.
std::string ToString(const IntrinsicsOptions& options);

// The board views in a folder: regular files with an image extension (any case), sorted by
// name.
// Throws util::ConfigError naming the folder when it is missing or holds no images.
std::vector<std::string> ListImages(const std::string& folder);

// What `intrinsics` prints after the per-view progress: views dropped, per-view RMS, the camera
// and a coverage warning. Pure.
std::string IntrinsicsReport(const IntrinsicsResult& result);

// Runs `intrinsics`: 0 when the camera file was written. Throws util::ConfigError naming the
// option, folder or file for bad options, missing or unusable views and failed calibrations.
int RunIntrinsics(const IntrinsicsOptions& options);

// `birdseye-calib zone`.
struct ZoneOptions {
  std::string camera;    // --camera: camera file (OpenCV or ROS YAML)
  std::string field;     // --field: field layout YAML
  std::string image;     // --image: image of the floor from this camera (or --node)
  std::string node;      // --node: a node's --serve endpoint, tcp://HOST:5560, to take live frames from (or --image)
  int frames = 30;       // --frames: live frames pooled with --node (1..1000)
  double timeout_s = 5;  // --timeout: longest wait for one frame from --node, s (0.1..600)
  std::string out;       // --out: zone file to write
  std::string overlay;   // --overlay: also write an overlay image here ("": none)
  ZoneCalibOptions calib;  // --name, --inlier-px (px), --decimate, --focal-sigma, --centre-sigma (px); the rest at their defaults
  std::string refine_lens = "auto";  // --refine-lens: auto (when held-out tags gain), on, off
  // False with *why naming the option as typed (--inlier-px, ...) and its accepted range.
  bool Check(std::string* why) const;
};

// The options on one line, "camera=... field=... image=...", names as the flags without dashes.
std::string ToString(const ZoneOptions& options);

// What `zone` prints: per-tag residuals, ignored tags, the camera's position and the fit, the
// lens refinement (rule, parameters moved, held-out residuals), the floor uncertainty, the tags
// seen on only some of the pooled frames, and the surveyed tags never seen. Pure.
std::string ZoneReport(const ZoneCalibResult& result);

// Runs `zone`: 0 when the zone file (and the overlay) were written. With --node, grabs --frames
// successive live frames from the node (printing the known tags of each) and pools them. Throws
// util::ConfigError naming the option or file for bad options, unreadable files, an image of
// another size than the camera's, a node that does not answer, and a failed registration.
int RunZone(const ZoneOptions& options);

// `birdseye-calib survey`.
struct SurveyCommandOptions {
  std::string field;      // --field: field layout; tags may be written surveyed: false
  std::string zones;      // --zones: zone files, comma-separated (intrinsics and a pose hint each)
  std::string images;     // --images: per zone, in the same order, an image or a folder of frames (or --node)
  std::string node;       // --node: per zone, in the same order, its node's --serve endpoint tcp://HOST:PORT (or --images)
  int frames = 10;        // --frames: live frames taken from each --node (1..1000)
  double timeout_s = 5;   // --timeout: longest wait for one frame from a --node, s (0.1..600)
  std::string anchors;    // --anchors: tag ids held fixed, comma-separated ("": every surveyed tag)
  std::string distances;  // --distances: file of "ID ID METRES [SIGMA_M]" lines ("": none)
  std::string out;        // --out: surveyed field file to write
  std::string zones_out;  // --zones-out: folder for the zone files re-registered on it ("": none)
  SurveyOptions survey;   // --huber-px (px), --flag-mm (mm); anchors from --anchors
  vision::TagDetectorOptions detector;  // --decimate
  // False with *why naming the option as typed and its accepted range.
  bool Check(std::string* why) const;
};

// The options on one line, "field=... zones=... images=...", names as the flags without dashes.
std::string ToString(const SurveyCommandOptions& options);

// Reads a --distances file: one "ID ID METRES [SIGMA_M]" per line (default sigma 1 mm), '#'
// comments. Throws util::ConfigError naming the file and line.
std::vector<TagDistance> LoadTagDistances(const std::string& path);

// What `survey` prints: the tag table, the camera poses, the groups of cameras and their
// anchors, unconnected zones, never-seen and flagged tags. Pure.
std::string SurveyReport(const SurveyResult& result);

// Runs `survey`: 0 when the field (and the zone files) were written. With --node, takes --frames
// successive live frames from each zone's node (remote::CameraClient, printing the floor tags of
// each) instead of reading images. Throws util::ConfigError naming the option or file for bad
// options, unreadable files, images of another size than their zone's camera, a node that does
// not answer, and a survey that cannot be solved.
int RunSurvey(const SurveyCommandOptions& options);

}  // namespace birdseye::calib
