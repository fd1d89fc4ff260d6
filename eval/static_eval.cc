#include "eval/static_eval.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/field/field_layout.h"
#include "core/util/config_error.h"
#include "core/util/delimited.h"
#include "core/report/figures.h"
#include "core/report/table.h"

namespace birdseye::eval {

std::vector<SurveyedPosition> LoadPositions(const std::string& path) {
  util::DelimitedOptions options;
  options.split = util::Split::kComma;  // empty cells kept: "p1,100,1,1,,," has 7
  options.header_column = 1;            // a first row whose tag is not a number ("name,tag,...") is the header
  const auto file = util::ReadDelimited(path, options, "positions file");
  std::vector<SurveyedPosition> out;
  for (const auto& row : file.rows) {
    const auto& c = row.cells;
    if (c.size() < 4 || c.size() > 7 || c.size() == 6) {
      throw util::ConfigError(path, row.Where(), "expected name,tag,x,y[,group[,t_from,t_to]]");
    }
    SurveyedPosition p;
    p.name = c[0];
    if (p.name.empty() || p.name.size() > field::kMaxNameLength) {
      throw util::ConfigError(path, row.Where() + " column name",
                              "expected 1.." + std::to_string(field::kMaxNameLength) + " characters, got " + std::to_string(p.name.size()));
    }
    auto number = [&](size_t i, const char* column) { return util::NumberCell(file, row, i, column); };
    const double tag = number(1, "tag");
    if (!(tag >= 0 && tag < field::kTagIds) || tag != std::floor(tag)) {
      throw util::ConfigError(path, row.Where() + " column tag",
                              "expected a tag36h11 id (an integer in 0.." + std::to_string(field::kTagIds - 1) + "), got " + c[1]);
    }
    p.tag = static_cast<int>(tag);
    const util::Range coordinate = util::Within(-field::kMaxCoordinate, field::kMaxCoordinate, "m");
    p.x = util::CheckRange(number(2, "x"), coordinate, path, row.Where() + " column x");
    p.y = util::CheckRange(number(3, "y"), coordinate, path, row.Where() + " column y");
    if (c.size() >= 5) {
      p.group = c[4];
      if (!p.group.empty() && p.group != "central" && p.group != "dispersed") {
        throw util::ConfigError(path, row.Where() + " column group", "expected central, dispersed or empty, got '" + p.group + "'");
      }
    }
    if (c.size() == 7) {
      p.t_from = c[5].empty() ? -1e300 : number(5, "t_from");
      p.t_to = c[6].empty() ? 1e300 : number(6, "t_to");
      if (!(p.t_from <= p.t_to)) {
        throw util::ConfigError(path, row.Where() + " column t_to", "must not be before t_from (" + c[5] + "), got " + c[6]);
      }
    }
    out.push_back(p);
  }
  if (out.empty()) throw util::ConfigError(path, "", "no positions in the file");
  // Groups left empty: central when nearer the centroid than the median distance.
  double cx = 0, cy = 0;
  for (const auto& p : out) cx += p.x / out.size(), cy += p.y / out.size();
  std::vector<double> d;
  for (const auto& p : out) d.push_back(std::hypot(p.x - cx, p.y - cy));
  std::vector<double> sorted = d;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (size_t i = 0; i < out.size(); ++i) {
    if (out[i].group.empty()) out[i].group = d[i] < median ? "central" : "dispersed";
  }
  return out;
}

bool StaticOptions::Check(std::string* why) const {
  if (samples >= 0) return true;
  if (why) *why = "--samples must be 0 (all) or a positive count, got " + std::to_string(samples);
  return false;
}

namespace {
AxisStats Axis(const std::vector<double>& v) {
  AxisStats a;
  if (v.empty()) return a;
  for (double x : v) a.mean += x / v.size();
  double sq = 0;
  for (double x : v) sq += (x - a.mean) * (x - a.mean);
  a.std = v.size() > 1 ? std::sqrt(sq / (v.size() - 1)) : 0;
  return a;
}

PositionResult Measure(const SurveyedPosition& p, const std::vector<const Sighting*>& samples) {
  PositionResult r;
  r.position = p;
  std::vector<double> xs, ys;
  std::set<std::string> zones;
  for (const auto* s : samples) {
    xs.push_back(s->x);
    ys.push_back(s->y);
    zones.insert(s->zone);
  }
  r.zones.assign(zones.begin(), zones.end());
  r.samples = samples.size();
  r.x = Axis(xs);
  r.y = Axis(ys);
  r.error_x = std::abs(r.x.mean - p.x);
  r.error_y = std::abs(r.y.mean - p.y);
  r.error = std::hypot(r.x.mean - p.x, r.y.mean - p.y);
  return r;
}

GroupSummary Summary(const std::string& name, const std::vector<PositionResult>& rs) {
  GroupSummary g;
  g.name = name;
  for (const auto& r : rs) {
    if (r.samples == 0) continue;
    ++g.positions;
    g.error_x += r.error_x, g.error_y += r.error_y, g.error += r.error, g.std_x += r.x.std, g.std_y += r.y.std;
  }
  if (g.positions) {
    const double k = 1.0 / g.positions;
    g.error_x *= k, g.error_y *= k, g.error *= k, g.std_x *= k, g.std_y *= k;
  }
  return g;
}
}  // namespace

StaticResult EvaluateStatic(const std::vector<SurveyedPosition>& positions, const FrameLog& frames, const StaticOptions& o) {
  StaticResult out;
  std::map<std::string, std::vector<PositionResult>> by_zone;
  for (const auto& p : positions) {
    std::vector<const Sighting*> samples;
    std::map<std::string, std::vector<const Sighting*>> zone_samples;
    for (const auto& s : frames.sightings) {
      if (s.tag != p.tag || s.t < p.t_from || s.t > p.t_to) continue;
      if (o.samples == 0 || samples.size() < static_cast<size_t>(o.samples)) samples.push_back(&s);
      auto& z = zone_samples[s.zone];
      if (o.samples == 0 || z.size() < static_cast<size_t>(o.samples)) z.push_back(&s);
    }
    out.positions.push_back(Measure(p, samples));
    if (samples.empty()) ++out.missing;
    for (const auto& [zone, zs] : zone_samples) by_zone[zone].push_back(Measure(p, zs));
  }
  out.groups.push_back(Summary("all", out.positions));
  for (const char* g : {"central", "dispersed"}) {
    std::vector<PositionResult> rs;
    for (const auto& r : out.positions) {
      if (r.position.group == g) rs.push_back(r);
    }
    out.groups.push_back(Summary(g, rs));
  }
  for (const auto& [zone, rs] : by_zone) out.zones.push_back(Summary(zone, rs));
  return out;
}

std::string StaticMarkdown(const StaticResult& r) {
  report::Table positions({{"position"}, {"tag"}, {"group"}, {"zones"}, {"samples"}, {"real x", "%.1f"}, {"x"}, {"real y", "%.1f"},
                           {"y"}, {"error x", "%.3f"}, {"error y", "%.3f"}, {"error", "%.3f"}});
  for (const auto& p : r.positions) {
    std::string zones;
    for (const auto& z : p.zones) zones += (zones.empty() ? "" : " ") + z;
    if (p.samples == 0) {
      positions.AddRow({p.position.name, p.position.tag, p.position.group, "-", 0, 1000 * p.position.x, "-", 1000 * p.position.y, "-",
                        "-", "-", "-"});
    } else {
      positions.AddRow({p.position.name, p.position.tag, p.position.group, zones, p.samples, 1000 * p.position.x,
                        report::Format("%.2f +- %.3f", 1000 * p.x.mean, 1000 * p.x.std), 1000 * p.position.y,
                        report::Format("%.2f +- %.3f", 1000 * p.y.mean, 1000 * p.y.std), 1000 * p.error_x, 1000 * p.error_y,
                        1000 * p.error});
    }
  }
  std::string s = "Per position (mean +- std of the samples; errors are |mean - surveyed|), mm\n\n" + positions.ToMarkdown();
  auto table = [&](const char* title, const std::vector<GroupSummary>& gs) {
    report::Table t({{"set"}, {"positions"}, {"mean error x", "%.3f"}, {"mean error y", "%.3f"}, {"mean error", "%.3f"},
                     {"mean std x", "%.3f"}, {"mean std y", "%.3f"}});
    for (const auto& g : gs) {
      t.AddRow({g.name, g.positions, 1000 * g.error_x, 1000 * g.error_y, 1000 * g.error, 1000 * g.std_x, 1000 * g.std_y});
    }
    s += "\n" + std::string(title) + ", mm\n\n" + t.ToMarkdown();
  };
  table("All, centralised and dispersed positions (Table III of the SSL paper)", r.groups);
  table("Per zone, from each zone's own samples (Tables IV-V)", r.zones);
  if (r.missing) s += "\n" + std::to_string(r.missing) + " position(s) had no samples.\n";
  return s;
}

std::string StaticCsv(const StaticResult& r) {
  report::Table t({{"position"}, {"tag"}, {"group"}, {"samples"}, {"real_x_m"}, {"mean_x_m"}, {"std_x_m"}, {"real_y_m"}, {"mean_y_m"},
                   {"std_y_m"}, {"error_x_m"}, {"error_y_m"}, {"error_m"}});
  for (const auto& p : r.positions) {
    t.AddRow({p.position.name, p.position.tag, p.position.group, p.samples, p.position.x, p.x.mean, p.x.std, p.position.y, p.y.mean,
              p.y.std, p.error_x, p.error_y, p.error});
  }
  return t.ToCsv();
}

bool StaticFigure(const StaticResult& r, const std::string& path, std::string* why) {
  std::vector<cv::Point2d> pts;
  double largest = 0;
  for (const auto& p : r.positions) {
    pts.push_back({p.position.x, p.position.y});
    if (p.samples) largest = std::max(largest, p.error);
  }
  // The largest error is drawn a tenth of the map's extent long.
  double extent = 0.5;
  for (const auto& a : pts) {
    for (const auto& b : pts) extent = std::max(extent, std::hypot(a.x - b.x, a.y - b.y));
  }
  const double scale = largest > 0 ? 0.1 * extent / largest : 1;
  char title[160];
  std::snprintf(title, sizeof(title), "Error of the mean at each position (arrows x%.0f; largest %.2f mm)", scale, 1000 * largest);
  report::Figure f(900, 700, title, "x, m", "y, m");
  f.FitRange(pts, 0.15, true);
  for (const auto& p : r.positions) {
    const cv::Scalar c = p.position.group == "central" ? report::kBlue : report::kOrange;
    f.Points({{p.position.x, p.position.y}}, p.samples ? c : report::kRed, 4);
    if (p.samples) {
      f.Arrow({p.position.x, p.position.y},
              {p.position.x + scale * (p.x.mean - p.position.x), p.position.y + scale * (p.y.mean - p.position.y)}, c);
    }
    f.Text({p.position.x, p.position.y}, " " + p.position.name, report::kBlack, 0.4);
  }
  f.Legend({{"central", report::kBlue}, {"dispersed", report::kOrange}, {"no samples", report::kRed}});
  return f.Save(path, why);
}

}  // namespace birdseye::eval
