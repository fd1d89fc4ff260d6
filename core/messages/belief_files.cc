#include "core/messages/belief_files.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/util/config_error.h"

namespace birdseye::messages {

std::vector<TimedObservation> LoadObservations(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw util::ConfigError(path, "", "observation file not found or unreadable");
  std::vector<TimedObservation> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
    TimedObservation o;
    bool ok = cells.size() == 4;
    if (ok) {
      try {
        size_t used = 0;
        o.t = std::stod(cells[0], &used);
        o.object.label = cells[1];
        o.object.x = std::stod(cells[2]);
        o.object.y = std::stod(cells[3]);
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(o.t) || !std::isfinite(o.object.x) || !std::isfinite(o.object.y)) {
      if (out.empty() && n == 1) continue;  // a header row
      throw util::ConfigError(path, "line " + std::to_string(n), "expected t,label,x,y");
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
