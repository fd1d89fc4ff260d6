#include "plan/planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/report/figures.h"
#include "core/report/table.h"
#include "core/util/config_error.h"
#include "core/util/delimited.h"

namespace birdseye::plan {

namespace {
double Lerp(const std::vector<DetectionModel::Point>& pts, double x, double DetectionModel::Point::*field) {
  if (pts.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (x <= pts.front().edge_px) return pts.front().*field;
  if (x >= pts.back().edge_px) return pts.back().*field;
  const auto hi = std::lower_bound(pts.begin(), pts.end(), x, [](const auto& p, double v) { return p.edge_px < v; });
  const auto lo = hi - 1;
  const double f = (x - lo->edge_px) / (hi->edge_px - lo->edge_px);
  return (*lo).*field + f * ((*hi).*field - (*lo).*field);
}
}  // namespace

double DetectionModel::Probability(double edge_px) const { return Lerp(points, edge_px, &Point::probability); }

double DetectionModel::MeanError(double edge_px) const {
  // Only points with detections carry an error.
  std::vector<Point> detected;
  for (const auto& p : points) {
    if (p.probability > 0) detected.push_back(p);
  }
  return Lerp(detected, edge_px, &Point::mean_error_m);
}

DetectionModel LoadDetectionModel(const std::string& path) {
  util::DelimitedOptions options;
  options.split = util::Split::kComma;
  options.header_column = 0;  // "edge_px,..."
  const auto file = util::ReadDelimited(path, options, "detection model (birdseye-sim sweep --out DIR writes DIR/detection_model.csv)");
  DetectionModel m;
  m.source = path;
  for (const auto& row : file.rows) {
    // edge_px,trials,detected,probability,mean_error_m
    std::vector<double> v(row.cells.size());
    bool ok = v.size() == 5;
    for (size_t i = 0; ok && i < v.size(); ++i) ok = util::ParseNumber(row.cells[i], &v[i]);
    if (!ok || !(v[3] >= 0 && v[3] <= 1)) {
      throw util::ConfigError(path, row.Where(), "expected edge_px,trials,detected,probability,mean_error_m");
    }
    m.points.push_back({v[0], v[3], v[4]});
  }
  if (m.points.empty()) throw util::ConfigError(path, "", "no rows");
  std::sort(m.points.begin(), m.points.end(), [](const auto& a, const auto& b) { return a.edge_px < b.edge_px; });
  return m;
}

bool PlanInput::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(room_width > 0 && room_length > 0 && std::isfinite(room_width) && std::isfinite(room_length))) {
    return fail("--room: both sides must be positive, m");
  }
  if (!(tag_height >= 0)) return fail("--tag-height must not be negative, m");
  if (!(camera_height > tag_height + 0.2)) return fail("--camera-height must be at least 0.2 m above --tag-height");
  if (!(tag_size > 0.005)) return fail("--tag must exceed 0.005 m (5 mm)");
  if (!(overlap == -1 || overlap >= 0)) return fail("--overlap must be -1 (half a tag diagonal) or at least 0 m");
  if (!(camera_price >= 0)) return fail("--price must not be negative");
  if (!(min_probability > 0 && min_probability <= 1)) return fail("--min-probability must be within (0, 1]");
  std::string c;
  if (!camera.Check(&c)) return fail("--camera/--resolution/--hfov: " + c);
  return true;
}

geometry::CameraModel MakeCamera(geometry::LensModel model, int width, int height, double hfov_deg) {
  geometry::CameraModel c;
  c.model = model;
  c.width = width;
  c.height = height;
  const double half = hfov_deg * M_PI / 360;
  c.fx = c.fy = model == geometry::LensModel::kFisheye ? (width / 2.0) / half : (width / 2.0) / std::tan(half);
  c.cx = (width - 1) / 2.0;  // the centre of the pixel grid (OpenCV: pixel centres at integers)
  c.cy = (height - 1) / 2.0;
  if (model == geometry::LensModel::kFisheye) c.distortion = {0, 0, 0, 0};
  return c;
}

namespace {
// A floor offset (dx, dy) from the point under the camera, at depth d, in pixels; nullopt
// outside the image (margin px).
std::optional<Eigen::Vector2d> Pixel(const geometry::CameraModel& cam, double dx, double dy, double d, double margin) {
  const auto p = cam.Project({dx, -dy, d});
  if (!p || p->x() < margin || p->y() < margin || p->x() > cam.width - 1 - margin || p->y() > cam.height - 1 - margin) {
    return std::nullopt;
  }
  return p;
}

// The largest axis-aligned rectangle centred on the origin (half extents) whose corners and edge
// midpoints all satisfy ok(x, y), searching half widths up to limit.
template <typename Ok>
std::pair<double, double> LargestRectangle(const Ok& ok, double limit) {
  auto inside = [&](double a, double b) {
    return ok(a, b) && ok(-a, b) && ok(a, -b) && ok(-a, -b) && ok(a, 0) && ok(-a, 0) && ok(0, b) && ok(0, -b);
  };
  auto widest = [&](auto fits) {
    double lo = 0, hi = limit;
    if (!fits(lo)) return -1.0;
    for (int k = 0; k < 60; ++k) {
      const double m = 0.5 * (lo + hi);
      (fits(m) ? lo : hi) = m;
    }
    return lo;
  };
  const double a_max = widest([&](double a) { return inside(a, 0); });
  if (a_max <= 0) return {0, 0};
  double best_a = 0, best_b = 0;
  for (int i = 1; i <= 400; ++i) {
    const double a = a_max * i / 400;
    if (!inside(a, 0)) break;
    const double b = widest([&](double b) { return inside(a, b); });
    if (a * b > best_a * best_b) best_a = a, best_b = b;
  }
  return {best_a, best_b};
}

// The shortest edge (px) of a tag centred (dx, dy) from under the camera, worst over yaws 0 and
// 45 degrees; 0 when some corner leaves the image (2 px margin, as the detector needs).
double EdgeAt(const geometry::CameraModel& cam, double dx, double dy, double d, double size) {
  double worst = std::numeric_limits<double>::infinity();
  for (double yaw : {0.0, M_PI / 4}) {
    Eigen::Vector2d px[4];
    const double c = std::cos(yaw), s = std::sin(yaw), h = size / 2;
    const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
    for (int k = 0; k < 4; ++k) {
      const auto p = Pixel(cam, dx + c * corners[k][0] - s * corners[k][1], dy + s * corners[k][0] + c * corners[k][1], d, 2);
      if (!p) return 0;
      px[k] = *p;
    }
    for (int k = 0; k < 4; ++k) worst = std::min(worst, (px[k] - px[(k + 1) % 4]).norm());
  }
  return worst;
}

// n cameras whose usable half extent (tag centres seen whole) is `half`, spread so the usable
// regions cover the tag centres' range [lo, hi].
std::vector<double> Spread(int n, double lo, double hi, double half) {
  if (n == 1) return {0.5 * (lo + hi)};
  std::vector<double> c;
  const double step = (hi - lo - 2 * half) / (n - 1);
  for (int i = 0; i < n; ++i) c.push_back(lo + half + i * step);
  return c;
}
}  // namespace

Plan MakePlan(const PlanInput& in, const DetectionModel& model, double grid_step) {
  Plan p;
  p.input = in;
  const double d = in.camera_height - in.tag_height;
  const auto [a, b] = LargestRectangle([&](double x, double y) { return Pixel(in.camera, x, y, d, 0).has_value(); }, 100 * d);
  p.footprint_width = 2 * a;
  p.footprint_length = 2 * b;
  // Where a camera is usable: tag centres from which a whole tag is in view (2 px margin) with
  // the model's detection probability at least min_probability; the largest such rectangle.
  auto usable = [&](double x, double y) {
    const double e = EdgeAt(in.camera, x, y, d, in.tag_size);
    return e > 0 && model.Probability(e) >= in.min_probability;
  };
  auto [ua, ub] = LargestRectangle(usable, 2 * a);
  ua -= 1e-6;  // rounding: the outermost tag centres sit exactly on the border
  ub -= 1e-6;
  const double overlap = in.overlap >= 0 ? in.overlap : 0.5 * in.tag_size * std::sqrt(2.0);
  p.input.overlap = overlap;
  p.usable_width = 2 * ua;
  p.usable_length = 2 * ub;
  if (!(2 * ua > overlap && 2 * ub > overlap)) {
    char text[300];
    std::snprintf(text, sizeof(text), "no usable region: under the camera a tag spans %.1f px, detected with probability %.2f "
                  "(need %.2f, and room for the %.2f m overlap); hang the cameras lower, use more pixels or a bigger tag",
                  EdgeAt(in.camera, 0, 0, d, in.tag_size), model.Probability(EdgeAt(in.camera, 0, 0, d, in.tag_size)),
                  in.min_probability, overlap);
    throw util::ConfigError("birdseye-plan", "", text);
  }
  // Tag centres range over the room less half a tag at each wall.
  const double h = in.tag_size / 2, lx = in.room_width - 2 * h, ly = in.room_length - 2 * h;
  auto count = [&](double span, double usable) {
    return usable >= span ? 1 : static_cast<int>(std::ceil((span - overlap) / (usable - overlap) - 1e-9));
  };
  p.nx = count(lx, 2 * ua);
  p.ny = count(ly, 2 * ub);
  const auto xs = Spread(p.nx, h, in.room_width - h, ua), ys = Spread(p.ny, h, in.room_length - h, ub);
  p.overlap_x = p.nx > 1 ? p.footprint_width - (xs[1] - xs[0]) : 0;
  p.overlap_y = p.ny > 1 ? p.footprint_length - (ys[1] - ys[0]) : 0;
  int k = 0;
  for (double y : ys) {
    for (double x : xs) p.cameras.push_back({"zone" + std::to_string(++k), x, y});
  }
  // Evaluate room points: the best camera at each.
  double worst = std::numeric_limits<double>::infinity(), sum_edge = 0, sum_p = 0, sum_e = 0;
  int points = 0, covered = 0, with_error = 0;
  const int gx = std::max(2, static_cast<int>(std::ceil(in.room_width / grid_step)) + 1);
  const int gy = std::max(2, static_cast<int>(std::ceil(in.room_length / grid_step)) + 1);
  for (int j = 0; j < gy; ++j) {
    for (int i = 0; i < gx; ++i) {
      // Tag centres can come no nearer the walls than half a tag.
      const double h = in.tag_size / 2;
      const double x = h + (in.room_width - 2 * h) * i / (gx - 1), y = h + (in.room_length - 2 * h) * j / (gy - 1);
      double best = 0;
      for (const auto& c : p.cameras) best = std::max(best, EdgeAt(in.camera, x - c.x, y - c.y, d, in.tag_size));
      ++points;
      worst = std::min(worst, best);
      if (best > 0) {
        ++covered;
        sum_edge += best;
        sum_p += model.Probability(best);
        const double e = model.MeanError(best);
        if (std::isfinite(e)) sum_e += e, ++with_error;
      }
    }
  }
  p.worst_edge_px = worst;
  p.covered_fraction = double(covered) / points;
  p.mean_edge_px = covered ? sum_edge / covered : 0;
  p.worst_probability = worst > 0 ? model.Probability(worst) : 0;
  p.mean_probability = sum_p / points;
  p.worst_error_m = worst > 0 ? model.MeanError(worst) : std::numeric_limits<double>::quiet_NaN();
  p.mean_error_m = with_error ? sum_e / with_error : std::numeric_limits<double>::quiet_NaN();
  p.total_cost = in.camera_price * p.cameras.size();
  p.cost_per_m2 = p.total_cost / (in.room_width * in.room_length);
  return p;
}

std::string PlanMarkdown(const Plan& p, const DetectionModel& model) {
  const auto& in = p.input;
  using report::Format;
  std::string s = Format("Room %.2f x %.2f m; cameras %.2f m above the floor, %s lens %dx%d (fx %.1f px); tags %.1f cm at %.2f m.\n\n",
                         in.room_width, in.room_length, in.camera_height,
                         in.camera.model == geometry::LensModel::kFisheye ? "fisheye" : "pinhole", in.camera.width, in.camera.height,
                         in.camera.fx, 100 * in.tag_size, in.tag_height);
  report::Table t({{"figure"}, {"value"}});
  auto line = [&](const char* name, const std::string& value) { t.AddRow({name, value}); };
  line("zone grid (x by y)", Format("%d x %d = %zu", p.nx, p.ny, p.cameras.size()));
  line("footprint per camera at tag height", Format("%.2f x %.2f m", p.footprint_width, p.footprint_length));
  line("usable region per camera",
       Format("%.2f x %.2f m (tags whole in view, detected >= %.2f)", p.usable_width, p.usable_length, in.min_probability));
  line("overlap of neighbours", Format("%.2f m along x, %.2f m along y (least %.2f m)", p.overlap_x, p.overlap_y, in.overlap));
  line("pixels per tag edge, worst point", Format("%.1f px", p.worst_edge_px));
  line("pixels per tag edge, room average", Format("%.1f px", p.mean_edge_px));
  line("room covered (a whole tag in some view)", Format("%.1f %%", 100 * p.covered_fraction));
  line("predicted detection probability, worst point", Format("%.3f", p.worst_probability));
  line("predicted detection probability, room average", Format("%.3f", p.mean_probability));
  line("predicted mean position error, worst point", std::isfinite(p.worst_error_m) ? Format("%.3f mm", 1000 * p.worst_error_m) : "-");
  line("predicted mean position error, room average", std::isfinite(p.mean_error_m) ? Format("%.3f mm", 1000 * p.mean_error_m) : "-");
  line("cost", Format("%.0f", p.total_cost));
  line("cost per m^2", Format("%.1f (motion capture: about 700 $/m^2)", p.cost_per_m2));
  return s + t.ToMarkdown() + "\nPredictions from the detection model " + model.source + ".\n";
}

std::string CamerasCsv(const Plan& p) {
  report::Table t({{"name"}, {"x_m", "%.6g"}, {"y_m", "%.6g"}, {"height_m", "%.6g"}});
  for (const auto& c : p.cameras) t.AddRow({c.name, c.x, c.y, p.input.camera_height});
  return t.ToCsv();
}

bool CoverageFigure(const Plan& p, const std::string& path, std::string* why) {
  const auto& in = p.input;
  const double d = in.camera_height - in.tag_height, step = std::max(in.room_width, in.room_length) / 150;
  double top = 1;
  std::vector<std::pair<cv::Point2d, double>> cells;
  for (double y = step / 2; y < in.room_length; y += step) {
    for (double x = step / 2; x < in.room_width; x += step) {
      double best = 0;
      for (const auto& c : p.cameras) best = std::max(best, EdgeAt(in.camera, x - c.x, y - c.y, d, in.tag_size));
      cells.push_back({{x, y}, best});
      top = std::max(top, best);
    }
  }
  char title[200];
  std::snprintf(title, sizeof(title), "%zu cameras: pixels per tag edge, %.1f (dark) to %.1f px (light)", p.cameras.size(),
                p.worst_edge_px, top);
  report::Figure f(1000, 750, title, "x, m", "y, m");
  f.SetRange(-0.1 * in.room_width, 1.1 * in.room_width, -0.1 * in.room_length, 1.1 * in.room_length, true);
  for (const auto& [c, e] : cells) {
    // Uncovered red; else from dark (few px) to light blue (many).
    const double lo = p.worst_edge_px > 0 ? p.worst_edge_px : 0;
    const double t = top > lo + 1e-9 ? std::clamp((e - lo) / (top - lo), 0.0, 1.0) : 1.0;
    const cv::Scalar colour = e <= 0 ? report::kRed : cv::Scalar(255 - 120 * (1 - t), 230 - 180 * (1 - t), 150 - 150 * (1 - t));
    f.Rect({c.x - step / 2, c.y - step / 2}, {c.x + step / 2, c.y + step / 2}, colour, true);
  }
  f.Rect({0, 0}, {in.room_width, in.room_length}, report::kBlack, false, 2);
  for (const auto& c : p.cameras) {
    if (p.cameras.size() <= 4) {
      f.Rect({c.x - p.footprint_width / 2, c.y - p.footprint_length / 2}, {c.x + p.footprint_width / 2, c.y + p.footprint_length / 2},
             report::kGrey, false, 1);
    }
    f.Rect({c.x - p.usable_width / 2, c.y - p.usable_length / 2}, {c.x + p.usable_width / 2, c.y + p.usable_length / 2},
           report::kOrange, false, 2);
    f.Points({{c.x, c.y}}, report::kBlack, 4);
    f.Text({c.x, c.y}, " " + c.name, report::kBlack);
  }
  if (p.cameras.size() <= 4) {
    f.Legend({{"usable region", report::kOrange}, {"footprint at tag height", report::kGrey}, {"not covered", report::kRed}});
  } else {
    f.Legend({{"usable region", report::kOrange}, {"not covered", report::kRed}});
  }
  return f.Save(path, why);
}

}  // namespace birdseye::plan
