#pragma once
// images:DIR's capture times: DIR/times.csv, one row per image file,
//   file,t[,exposure]
// file: an image's name in DIR (no folder); t: its capture time, s (the start of row 0's
// exposure, as Frame::t_capture_ns; 0..9e9); exposure: its exposure time, s (0..1; omitted or
// empty: not known). A header line (a row whose t is not a number) is optional; '#' lines and
// blank lines are skipped.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace birdseye::node {

// The name images: looks for in its folder.
inline constexpr char kFrameTimesFile[] = "times.csv";

// One image's row of times.csv.
struct FrameTime {
  int64_t t_capture_ns = 0;  // ns, the row's t
  double exposure_s = 0;     // s; 0: not given
  int line = 0;              // its line in times.csv (1-based)
};

// Reads times.csv at `path`, keyed by file name. Throws util::ConfigError naming the file and
// "line N" (and the column: file, t, exposure) for a row without 2 or 3 cells, an empty file
// name or one with a folder, a number that is not one or out of range, a file named twice, or a
// file with no data rows.
std::map<std::string, FrameTime> ReadFrameTimes(const std::string& path);

// Checks that `times` (read from `path`) covers exactly `files` (names in the folder): throws
// util::ConfigError naming `path` and the first files missing from it (up to 5, and how many
// more), or a row naming a file that is not an image of the folder (its line).
void CheckFrameTimesCover(const std::map<std::string, FrameTime>& times, const std::vector<std::string>& files,
                          const std::string& path);

}  // namespace birdseye::node
