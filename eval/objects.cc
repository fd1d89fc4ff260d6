#include "eval/objects.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/report/table.h"
#include "core/util/config_error.h"

namespace birdseye::eval {

bool ObjectOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(radius_m > 0 && std::isfinite(radius_m))) return fail("--radius must be a positive distance, m");
  if (!(view_radius_m >= 0 && std::isfinite(view_radius_m))) return fail("--view-radius must be 0 (all) or a positive distance, m");
  if (!(max_gap_s > 0 && std::isfinite(max_gap_s))) return fail("--max-gap must be a positive number of seconds");
  return true;
}

ObjectResult EvaluateObjects(const std::string& robot, const std::vector<ObjectBelief>& beliefs,
                             const std::map<std::string, std::vector<Pose2>>& truth, const ObjectOptions& o) {
  ObjectResult r;
  r.robot = robot;
  std::vector<double> errors;
  const auto self = truth.find(robot);
  for (const auto& b : beliefs) {
    // Ground-truth objects at the belief's time.
    std::optional<Pose2> me;
    if (self != truth.end()) me = Interpolate(self->second, b.t, o.max_gap_s);
    if (o.view_radius_m > 0 && !me) continue;  // cannot tell what was in view
    struct TrueObject {
      std::string name;
      double x, y;
    };
    std::vector<TrueObject> real;
    bool any_truth = false;
    for (const auto& [name, traj] : truth) {
      if (name == robot) continue;
      const auto p = Interpolate(traj, b.t, o.max_gap_s);
      if (!p) continue;
      any_truth = true;
      if (o.view_radius_m > 0 && std::hypot(p->x - me->x, p->y - me->y) > o.view_radius_m) continue;
      real.push_back({name, p->x, p->y});
    }
    if (!any_truth && !me) continue;  // outside the recording: nothing to compare with
    // A believed object naming a robot birdseye did not see at that instant cannot be judged.
    std::vector<messages::ObservedObject> objects;
    for (const auto& obj : b.objects) {
      const auto named = truth.find(obj.label);
      if (named != truth.end() && obj.label != robot && !Interpolate(named->second, b.t, o.max_gap_s)) {
        ++r.unverifiable;
        continue;
      }
      objects.push_back(obj);
    }
    ++r.beliefs;
    r.believed += objects.size();
    r.truth += real.size();
    // Greedy matching by distance within the radius; a label naming a robot matches only it.
    struct Pair {
      double d;
      size_t i, j;
    };
    std::vector<Pair> pairs;
    for (size_t i = 0; i < objects.size(); ++i) {
      const bool named = truth.count(objects[i].label) > 0;
      for (size_t j = 0; j < real.size(); ++j) {
        if (named && real[j].name != objects[i].label) continue;
        const double d = std::hypot(objects[i].x - real[j].x, objects[i].y - real[j].y);
        if (d <= o.radius_m) pairs.push_back({d, i, j});
      }
    }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& c) { return a.d < c.d; });
    std::vector<bool> used_b(objects.size()), used_t(real.size());
    for (const auto& p : pairs) {
      if (used_b[p.i] || used_t[p.j]) continue;
      used_b[p.i] = used_t[p.j] = true;
      ++r.matched;
      errors.push_back(p.d);
    }
    r.hallucinations += std::count(used_b.begin(), used_b.end(), false);
    r.oversights += std::count(used_t.begin(), used_t.end(), false);
  }
  r.match_error_m = util::Summarise(errors);
  return r;
}

std::string ObjectsMarkdown(const std::vector<ObjectResult>& results, double radius_m) {
  std::ostringstream s;
  s << "Observed objects (match radius " << radius_m << " m)\n\n";
  report::Table t({{"robot"}, {"beliefs"}, {"believed"}, {"true"}, {"matched"}, {"hallucinations"}, {"hallucinated %", "%.1f"},
                   {"oversights"}, {"overseen %", "%.1f"}, {"matched error mm", "%.1f"}, {"unverifiable"}});
  for (const auto& r : results) {
    t.AddRow({r.robot, r.beliefs, r.believed, r.truth, r.matched, r.hallucinations, 100 * r.HallucinationRate(), r.oversights,
              100 * r.OversightRate(), 1000 * r.match_error_m.mean, r.unverifiable});
  }
  return s.str() + t.ToMarkdown();
}

std::string ObjectsCsv(const std::vector<ObjectResult>& results) {
  report::Table t({{"robot"}, {"beliefs"}, {"believed"}, {"true"}, {"matched"}, {"hallucinations"}, {"hallucination_rate"},
                   {"oversights"}, {"oversight_rate"}, {"matched_error_mean_m"}, {"unverifiable"}});
  for (const auto& r : results) {
    t.AddRow({r.robot, r.beliefs, r.believed, r.truth, r.matched, r.hallucinations, r.HallucinationRate(), r.oversights,
              r.OversightRate(), r.match_error_m.mean, r.unverifiable});
  }
  return t.ToCsv();
}

}  // namespace birdseye::eval
