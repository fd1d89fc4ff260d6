#include "eval/robustness.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/report/figures.h"
#include "core/report/table.h"

namespace birdseye::eval {

std::string ToString(Experiment e) {
  switch (e) {
    case Experiment::kStatic: return "static";
    case Experiment::kRemoved: return "removed";
    case Experiment::kDynamic: return "dynamic";
  }
  return "?";
}

bool RobustnessOptions::Check(std::string* why) const {
  if (visit_gap_s > 0 && std::isfinite(visit_gap_s)) return true;
  if (why) *why = "--visit-gap must be a positive number of seconds";
  return false;
}

double ExperimentResult::MeanRate() const {
  if (markers.empty()) return 0;
  double s = 0;
  for (const auto& m : markers) s += m.Rate();
  return s / markers.size();
}

ExperimentResult EvaluateRobustness(Experiment e, const std::vector<int>& tags, const FrameLog& log, const RobustnessOptions& o) {
  ExperimentResult r;
  r.experiment = e;
  for (const auto& [_, f] : log.frames) r.frames += f.size();
  for (int tag : tags) {
    // Capture times of the frames of each zone showing the tag (a frame counts once).
    std::map<std::string, std::set<double>> seen;
    for (const auto& s : log.sightings) {
      if (s.tag == tag) seen[s.zone].insert(s.t);
    }
    MarkerRate best{tag, 0, 0, ""};
    if (e == Experiment::kDynamic) {
      for (const auto& [zone, times] : seen) {
        const auto fit = log.frames.find(zone);
        if (fit == log.frames.end()) continue;
        std::vector<double> frames = fit->second;
        std::sort(frames.begin(), frames.end());
        const std::vector<double> hits(times.begin(), times.end());
        size_t start = 0;
        for (size_t i = 1; i <= hits.size(); ++i) {
          if (i < hits.size() && hits[i] - hits[i - 1] < o.visit_gap_s) continue;
          const double a = hits[start], b = hits[i - 1];
          best.frames += std::upper_bound(frames.begin(), frames.end(), b) - std::lower_bound(frames.begin(), frames.end(), a);
          best.detected += i - start;
          start = i;
        }
      }
    } else {
      for (const auto& [zone, frames] : log.frames) {
        const auto it = seen.find(zone);
        const size_t n = it == seen.end() ? 0 : it->second.size();
        MarkerRate m{tag, frames.size(), n, zone};
        if (best.frames == 0 || m.Rate() > best.Rate()) best = m;
      }
    }
    r.markers.push_back(best);
  }
  return r;
}

std::string RobustnessMarkdown(const std::vector<ExperimentResult>& results) {
  std::set<int> tags;
  for (const auto& r : results) {
    for (const auto& m : r.markers) tags.insert(m.tag);
  }
  std::vector<report::Column> columns = {{"experiment"}, {"frames"}};
  for (int t : tags) columns.push_back({"tag " + std::to_string(t), "%.1f"});
  columns.push_back({"mean", "%.1f"});
  report::Table table(columns);
  for (const auto& r : results) {
    std::vector<report::Cell> row = {ToString(r.experiment), r.frames};
    for (int t : tags) {
      const auto it = std::find_if(r.markers.begin(), r.markers.end(), [&](const MarkerRate& m) { return m.tag == t; });
      row.push_back(it == r.markers.end() ? report::Cell("-") : report::Cell(100 * it->Rate()));
    }
    row.push_back(100 * r.MeanRate());
    table.AddRow(row);
  }
  return "Marker detection robustness (Table 1 of the AGILO paper), % of frames\n\n" + table.ToMarkdown();
}

std::string RobustnessCsv(const std::vector<ExperimentResult>& results) {
  report::Table t({{"experiment"}, {"tag"}, {"zone"}, {"frames"}, {"detected"}, {"rate"}});
  for (const auto& r : results) {
    for (const auto& m : r.markers) t.AddRow({ToString(r.experiment), m.tag, m.zone, m.frames, m.detected, m.Rate()});
  }
  return t.ToCsv();
}

bool RobustnessFigure(const std::vector<ExperimentResult>& results, const std::string& path, std::string* why) {
  std::vector<int> tags;
  for (const auto& r : results) {
    for (const auto& m : r.markers) {
      if (std::find(tags.begin(), tags.end(), m.tag) == tags.end()) tags.push_back(m.tag);
    }
  }
  report::Figure f(900, 450, "Detection rate per marker and experiment", "marker (tag id)", "% of frames");
  f.SetRange(-0.6, tags.size() - 0.4, 0, 110);
  const double w = 0.8 / std::max<size_t>(1, results.size());
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (size_t k = 0; k < results.size(); ++k) {
    legend.push_back({ToString(results[k].experiment), report::SeriesColour(k)});
    for (const auto& m : results[k].markers) {
      const size_t i = std::find(tags.begin(), tags.end(), m.tag) - tags.begin();
      const double x = i - 0.4 + w * (k + 0.5);
      f.Bar(x, w * 0.9, std::max(0.8, 100 * m.Rate()), report::SeriesColour(k));  // a sliver shows 0 %
    }
  }
  for (size_t i = 0; i < tags.size(); ++i) f.Text({i - 0.25, 104}, std::to_string(tags[i]), report::kBlack, 0.4);
  f.Legend(legend);
  return f.Save(path, why);
}

}  // namespace birdseye::eval
