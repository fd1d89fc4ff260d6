#include "core/messages/belief_files.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "core/util/config_error.h"
#include "core/util/delimited.h"

namespace birdseye::messages {

std::vector<TimedObservation> LoadObservations(const std::string& path) {
  util::DelimitedOptions options;
  options.split = util::Split::kComma;
  options.header_column = 0;  // "t,label,x,y"
  const auto file = util::ReadDelimited(path, options, "observation file");
  std::vector<TimedObservation> out;
  for (const auto& row : file.rows) {
    if (row.cells.size() != 4) throw util::ConfigError(path, row.Where(), "expected t,label,x,y");
    TimedObservation o;
    o.object.label = row.cells[1];
    for (const auto& [i, column, value] : {std::tuple{0, "t", &o.t}, {2, "x", &o.object.x}, {3, "y", &o.object.y}}) {
      if (!util::ParseNumber(row.cells[i], value)) {
        throw util::ConfigError(path, row.Where() + " column " + column, "expected t,label,x,y; got '" + row.cells[i] + "'");
      }
    }
    out.push_back(o);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  return out;
}

std::vector<Belief> BeliefsFromFiles(const std::string& robot, const std::vector<geometry::Pose2>& poses,
                                     const std::vector<TimedObservation>& observations) {
  std::vector<Belief> out;
  auto ns = [](double t) { return static_cast<int64_t>(std::llround(t * 1e9)); };
  for (const auto& p : poses) {
    Belief b;
    b.robot = robot;
    b.t_ns = ns(p.t);
    b.has_pose = true;
    b.x = p.x;
    b.y = p.y;
    b.yaw = p.yaw;
    out.push_back(b);
  }
  // Observations join the pose nearest in time when it is within half the local pose spacing.
  for (const auto& o : observations) {
    const auto it = std::lower_bound(poses.begin(), poses.end(), o.t, [](const auto& p, double t) { return p.t < t; });
    size_t best = poses.size();
    double best_dt = 1e300;
    for (auto c : {it, it == poses.begin() ? it : it - 1}) {
      if (c == poses.end()) continue;
      const double dt = std::abs(c->t - o.t);
      if (dt < best_dt) best_dt = dt, best = static_cast<size_t>(c - poses.begin());
    }
    double spacing = 0;
    if (best < poses.size() && poses.size() > 1) {
      const size_t a = best == 0 ? 0 : best - 1, b = best + 1 < poses.size() ? best + 1 : best;
      spacing = (poses[b].t - poses[a].t) / double(b - a);
    }
    if (best < poses.size() && best_dt <= 0.5 * spacing + 1e-9) {
      out[best].objects.push_back(o.object);
    } else {
      Belief b;
      b.robot = robot;
      b.t_ns = ns(o.t);
      b.objects.push_back(o.object);
      out.push_back(b);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; });
  // Object-only beliefs at the same instant merge.
  std::vector<Belief> merged;
  for (auto& b : out) {
    if (!merged.empty() && !b.has_pose && !merged.back().has_pose && merged.back().t_ns == b.t_ns) {
      merged.back().objects.insert(merged.back().objects.end(), b.objects.begin(), b.objects.end());
    } else {
      merged.push_back(std::move(b));
    }
  }
  return merged;
}

}  // namespace birdseye::messages
