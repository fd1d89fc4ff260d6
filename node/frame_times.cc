#include "node/frame_times.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/util/config_error.h"
#include "core/util/delimited.h"

namespace birdseye::node {

std::map<std::string, FrameTime> ReadFrameTimes(const std::string& path) {
  util::DelimitedOptions options;
  options.split = util::Split::kComma;
  options.header_column = 1;  // "file,t,exposure": t is no number
  const util::DelimitedFile file = util::ReadDelimited(path, options, "frame times file");
  std::map<std::string, FrameTime> times;
  for (const auto& row : file.rows) {
    if (row.cells.size() < 2 || row.cells.size() > 3) {
      throw util::ConfigError(path, row.Where(), "expected file,t[,exposure] (2 or 3 cells), got " + std::to_string(row.cells.size()));
    }
    const std::string& name = row.cells[0];
    if (name.empty() || name.find('/') != std::string::npos) {
      throw util::ConfigError(path, row.Where() + " column file", "expected an image's name in the folder (no '/'), got '" + name + "'");
    }
    FrameTime f;
    f.line = row.line;
    const double t = util::NumberCell(file, row, 1, "t");
    util::CheckRange(t, util::Within(0, 9e9, "s"), path, row.Where() + " column t");
    // Whole seconds and the fraction apart, so the product cannot overflow or round the whole
    // seconds; t itself is parsed as a double, so wall-clock times (~1.8e9 s) keep about 0.2 us,
    // not every nanosecond (enough for frame timing; exact digits would need a decimal parse).
    const double whole = std::floor(t);
    f.t_capture_ns = static_cast<int64_t>(whole) * 1'000'000'000 + static_cast<int64_t>(std::llround((t - whole) * 1e9));
    if (row.cells.size() == 3 && !row.cells[2].empty()) {
      f.exposure_s = util::CheckRange(util::NumberCell(file, row, 2, "exposure"), util::Within(0, 1, "s"), path,
                                      row.Where() + " column exposure");
    }
    const auto [it, fresh] = times.emplace(name, f);
    if (!fresh) {
      throw util::ConfigError(path, row.Where() + " column file",
                              "'" + name + "' is listed twice (first on line " + std::to_string(it->second.line) + ")");
    }
  }
  if (times.empty()) throw util::ConfigError(path, "", "no rows (expected file,t[,exposure] per image)");
  return times;
}

void CheckFrameTimesCover(const std::map<std::string, FrameTime>& times, const std::vector<std::string>& files,
                          const std::string& path) {
  const std::set<std::string> present(files.begin(), files.end());
  // Rows naming files that are not there, in line order: the first is reported.
  const FrameTime* stray = nullptr;
  std::string stray_name;
  for (const auto& [name, f] : times) {
    if (!present.count(name) && (!stray || f.line < stray->line)) {
      stray = &f;
      stray_name = name;
    }
  }
  if (stray) {
    throw util::ConfigError(path, "line " + std::to_string(stray->line) + " column file",
                            "'" + stray_name + "' is not an image file of the folder");
  }
  std::vector<std::string> missing;
  for (const auto& name : files) {
    if (!times.count(name)) missing.push_back(name);
  }
  if (missing.empty()) return;
  std::string list;
  for (size_t i = 0; i < missing.size() && i < 5; ++i) list += (i ? ", " : "") + missing[i];
  if (missing.size() > 5) list += " and " + std::to_string(missing.size() - 5) + " more";
  throw util::ConfigError(path, "", "no row for " + std::to_string(missing.size()) + " image file(s) of the folder: " + list +
                                        " (every image needs file,t[,exposure])");
}

}  // namespace birdseye::node
