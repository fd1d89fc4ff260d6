#include "calib/view_selector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <regex>

#include <opencv2/calib3d.hpp>

#include "core/util/config_error.h"

namespace birdseye::calib {

bool ViewSelectorOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (grid_cols < 1 || grid_cols > 64 || grid_rows < 1 || grid_rows > 64) {
    return fail("--cell-grid: expected 1..64 x 1..64 cells, got " + std::to_string(grid_cols) + "x" + std::to_string(grid_rows));
  }
  if (!(still_px > 0 && still_px <= 20)) return fail("--still-px: expected (0, 20] px");
  if (count < 3 || count > 10000) return fail("--count: expected 3..10000 views, got " + std::to_string(count));
  if (!(rough_fov_deg >= 10 && rough_fov_deg <= 170)) return fail("rough_fov_deg: expected 10..170 degrees");
  if (!(tilt_deg > 0 && tilt_deg < steep_deg && steep_deg < 80)) return fail("tilt_deg, steep_deg: expected 0 < tilt_deg < steep_deg < 80 degrees");
  return true;
}

bool ParseCellGrid(const std::string& text, int* cols, int* rows, std::string* why) {
  static const std::regex kGrid("([0-9]{1,3})[xX]([0-9]{1,3})");
  std::smatch m;
  if (!std::regex_match(text, m, kGrid)) return util::Reject(why, "--cell-grid: expected COLSxROWS such as 8x6, got '" + text + "'");
  *cols = std::stoi(m[1]);
  *rows = std::stoi(m[2]);
  return true;
}

std::optional<BoardTilt> EstimateTilt(const ViewCorners& view, cv::Size size, const ViewSelectorOptions& o) {
  if (view.image.size() < 4 || view.image.size() != view.object.size()) return std::nullopt;
  std::vector<cv::Point2f> board;
  for (const auto& p : view.object) board.emplace_back(p.x, p.y);
  const cv::Mat h = cv::findHomography(board, view.image, 0);
  if (h.empty()) return std::nullopt;
  // A pinhole camera with its principal point at the image centre and square pixels; its focal
  // length from the view itself (Zhang's two constraints on one homography: the board's axes are
  // orthogonal and of equal length), or the rough one when the board faces the camera too
  // squarely for that to be determined (then its tilt is small anyway).
  const double cx = 0.5 * size.width - 0.5, cy = 0.5 * size.height - 0.5;
  const cv::Matx33d centred = cv::Matx33d(1, 0, -cx, 0, 1, -cy, 0, 0, 1) * cv::Matx33d(h);
  double f = 0.5 * size.width / std::tan(0.5 * o.rough_fov_deg * M_PI / 180);
  {
    const cv::Matx33d& g = centred;
    const double a_num = -(g(0, 0) * g(0, 1) + g(1, 0) * g(1, 1)), a_den = g(2, 0) * g(2, 1);
    const double b_num = g(0, 0) * g(0, 0) + g(1, 0) * g(1, 0) - g(0, 1) * g(0, 1) - g(1, 1) * g(1, 1);
    const double b_den = g(2, 1) * g(2, 1) - g(2, 0) * g(2, 0);
    const double f2 = std::abs(a_den) > std::abs(b_den) ? a_num / a_den : b_num / b_den;
    if (std::isfinite(f2) && f2 > std::pow(0.1 * size.width, 2) && f2 < std::pow(10.0 * size.width, 2)) f = std::sqrt(f2);
  }
  const cv::Matx33d m = cv::Matx33d(1 / f, 0, 0, 0, 1 / f, 0, 0, 0, 1) * centred;
  cv::Vec3d r1(m(0, 0), m(1, 0), m(2, 0)), r2(m(0, 1), m(1, 1), m(2, 1));
  const double n1 = cv::norm(r1), n2 = cv::norm(r2);
  if (!(n1 > 0 && n2 > 0)) return std::nullopt;
  r1 /= n1;
  r2 /= n2;
  cv::Vec3d normal = r1.cross(r2);
  const double len = cv::norm(normal);
  if (!(len > 1e-9)) return std::nullopt;
  normal /= len;
  if (normal[2] < 0) normal = -normal;  // pointing away from the camera, whichever side was printed
  BoardTilt t;
  t.tilt_deg = std::acos(std::clamp(normal[2], -1.0, 1.0)) * 180 / M_PI;
  t.direction_deg = std::atan2(normal[1], normal[0]) * 180 / M_PI;
  return t;
}

int TiltBin(const BoardTilt& t, const ViewSelectorOptions& o) {
  if (t.tilt_deg < o.tilt_deg) return 0;
  const int quadrant = static_cast<int>(std::floor((t.direction_deg + 45 + 360) / 90)) % 4;  // 0 right, 1 down, 2 left, 3 up
  return 1 + quadrant + (t.tilt_deg >= o.steep_deg ? 4 : 0);
}

int TiltBin(const ViewCorners& view, cv::Size size, const ViewSelectorOptions& o) {
  const auto t = EstimateTilt(view, size, o);
  return t ? TiltBin(*t, o) : -1;
}

std::string TiltBinName(int bin) {
  static const char* kNames[kTiltBins] = {"flat", "right", "down", "left", "up", "steep-right", "steep-down", "steep-left", "steep-up"};
  return bin >= 0 && bin < kTiltBins ? kNames[bin] : "none";
}

ViewSelector::ViewSelector(const ViewSelectorOptions& options, cv::Size image_size)
    : options_(options), size_(image_size), cells_(options.grid_cols * options.grid_rows, false), tilts_(kTiltBins, false) {
  std::string why;
  if (!options_.Check(&why) || image_size.width <= 0 || image_size.height <= 0) {
    std::fprintf(stderr, "ViewSelector: bad options: %s\n", why.c_str());
    std::abort();
  }
}

std::vector<int> ViewSelector::CellsOf(const ViewCorners& view) const {
  std::vector<int> cells;
  for (const auto& p : view.image) {
    const int cx = std::clamp(static_cast<int>(options_.grid_cols * p.x / size_.width), 0, options_.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(options_.grid_rows * p.y / size_.height), 0, options_.grid_rows - 1);
    cells.push_back(cy * options_.grid_cols + cx);
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

namespace {

// RMS image motion between two detections of the same corners; -1 when they are not the same
// corners (another count, or other board points: a ChArUco board partly hidden).
double Motion(const ViewCorners& a, const ViewCorners& b) {
  if (a.image.size() != b.image.size() || a.object.size() != b.object.size() || a.image.empty()) return -1;
  double sum = 0;
  for (size_t i = 0; i < a.image.size(); ++i) {
    if (cv::norm(a.object[i] - b.object[i]) > 1e-6) return -1;
    const cv::Point2f d = a.image[i] - b.image[i];
    sum += d.dot(d);
  }
  return std::sqrt(sum / a.image.size());
}

std::string Format(const char* format, double v) {
  char text[64];
  std::snprintf(text, sizeof(text), format, v);
  return text;
}

}  // namespace

ViewVerdict ViewSelector::Feed(const std::optional<ViewCorners>& detection) {
  ViewVerdict v;
  if (!detection) {
    previous_.reset();
    v.kind = ViewVerdict::Kind::kNoBoard;
    v.reason = "no board";
    return v;
  }
  v.tilt_bin = TiltBin(*detection, size_, options_);
  if (previous_) v.motion_px = Motion(*previous_, *detection);
  const bool had_previous = previous_.has_value();
  previous_ = detection;
  if (v.motion_px < 0) {
    v.kind = ViewVerdict::Kind::kMoving;
    v.reason = had_previous ? "other corners than the previous frame (board moving or partly hidden)" : "board found; hold it still";
    return v;
  }
  if (v.motion_px > options_.still_px) {
    v.kind = ViewVerdict::Kind::kMoving;
    v.reason = "moving (" + Format("%.1f", v.motion_px) + " px between frames, still is " + Format("%.1f", options_.still_px) + ")";
    return v;
  }
  if (done()) {
    v.kind = ViewVerdict::Kind::kDone;
    v.reason = "enough views";
    return v;
  }
  const std::vector<int> cells = CellsOf(*detection);
  for (int c : cells) v.new_cells += cells_[c] ? 0 : 1;
  v.new_tilt = v.tilt_bin >= 0 && !tilts_[v.tilt_bin];
  if (v.new_cells == 0 && !v.new_tilt) {
    v.kind = ViewVerdict::Kind::kNothingNew;
    v.reason = "nothing new (cells covered, tilt " + TiltBinName(v.tilt_bin) + " already kept)";
    return v;
  }
  for (int c : cells) cells_[c] = true;
  if (v.tilt_bin >= 0) tilts_[v.tilt_bin] = true;
  ++kept_;
  v.kind = ViewVerdict::Kind::kKept;
  v.reason = "kept: " + std::to_string(v.new_cells) + " new cells" + (v.new_tilt ? ", new tilt " + TiltBinName(v.tilt_bin) : "");
  return v;
}

int ViewSelector::cells_covered() const { return static_cast<int>(std::count(cells_.begin(), cells_.end(), true)); }

int ViewSelector::tilt_bins_covered() const { return static_cast<int>(std::count(tilts_.begin(), tilts_.end(), true)); }

bool ViewSelector::full_coverage() const {
  if (cells_covered() < cells_total()) return false;
  for (int direction = 0; direction < 4; ++direction) {
    if (!tilts_[1 + direction] && !tilts_[5 + direction]) return false;
  }
  return true;
}

std::string ViewSelector::CoverageText(const std::optional<ViewCorners>& current) const {
  std::vector<bool> under(cells_.size(), false);
  if (current) {
    for (int c : CellsOf(*current)) under[c] = true;
  }
  std::string needed;
  for (int direction = 0; direction < 4; ++direction) {
    if (!tilts_[1 + direction] && !tilts_[5 + direction]) needed += (needed.empty() ? "" : ", ") + TiltBinName(1 + direction);
  }
  std::string s = "views " + std::to_string(kept_) + "/" + std::to_string(options_.count) + ", cells " +
                  std::to_string(cells_covered()) + "/" + std::to_string(cells_total()) + ", tilts " +
                  std::to_string(tilt_bins_covered()) + "/" + std::to_string(kTiltBins);
  s += needed.empty() ? " (every direction tilted)\n" : " (tilt the board: " + needed + ")\n";
  for (int y = 0; y < options_.grid_rows; ++y) {
    s += "  ";
    for (int x = 0; x < options_.grid_cols; ++x) {
      const int c = y * options_.grid_cols + x;
      s += cells_[c] ? '#' : under[c] ? 'o' : '.';
    }
    s += '\n';
  }
  return s;
}

}  // namespace birdseye::calib
