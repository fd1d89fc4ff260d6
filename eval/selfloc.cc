#include "eval/selfloc.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/pose.h"
#include "core/report/table.h"
#include "core/util/config_error.h"

namespace birdseye::eval {

bool SelflocOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(max_gap_s > 0 && std::isfinite(max_gap_s))) return fail("--max-gap must be a positive number of seconds");
  if (!std::isfinite(time_offset_s)) return fail("--time-offset must be a finite number of seconds");
  return true;
}

namespace {
// SE(2) relative motion from a to b, in a's frame.
Pose2 Between(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw), dx = b.x - a.x, dy = b.y - a.y;
  return {b.t - a.t, c * dx + s * dy, -s * dx + c * dy, geometry::WrapAngle(b.yaw - a.yaw)};
}
}  // namespace

SelflocResult EvaluateSelfloc(const std::string& robot, const std::vector<Pose2>& truth, const std::vector<Pose2>& belief,
                              const SelflocOptions& o) {
  SelflocResult r;
  r.robot = robot;
  std::vector<double> pos, head, rpe_t, rpe_r;
  std::vector<std::pair<Pose2, Pose2>> pairs;  // (belief, truth)
  double bx = 0, by = 0;
  for (const auto& b0 : belief) {
    Pose2 b = b0;
    b.t += o.time_offset_s;
    const auto t = Interpolate(truth, b.t, o.max_gap_s);
    if (!t) {
      ++r.unmatched;
      continue;
    }
    pairs.emplace_back(b, *t);
    pos.push_back(std::hypot(b.x - t->x, b.y - t->y));
    head.push_back(std::abs(geometry::WrapAngle(b.yaw - t->yaw)) * 180 / M_PI);
    bx += b.x - t->x;
    by += b.y - t->y;
  }
  for (size_t i = 0; i + 1 < pairs.size(); ++i) {
    // evo's RPE: E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j), Q truth, P estimate.
    const Pose2 dq = Between(pairs[i].second, pairs[i + 1].second), dp = Between(pairs[i].first, pairs[i + 1].first);
    const Pose2 e = Between(dq, dp);
    rpe_t.push_back(std::hypot(e.x, e.y));
    rpe_r.push_back(std::abs(e.yaw) * 180 / M_PI);
  }
  r.matched = pairs.size();
  r.position_errors_m = pos;
  r.position_m = util::Summarise(pos);
  r.heading_deg = util::Summarise(head);
  r.rpe_trans_m = util::Summarise(rpe_t);
  r.rpe_rot_deg = util::Summarise(rpe_r);
  if (!pairs.empty()) {
    r.bias_x_m = bx / pairs.size();
    r.bias_y_m = by / pairs.size();
  }
  return r;
}

std::string SelflocMarkdown(const std::vector<SelflocResult>& results) {
  report::Table t({{"robot"}, {"poses"}, {"pos RMSE mm", "%.1f"}, {"pos std mm", "%.1f"}, {"heading RMSE deg", "%.2f"},
                   {"heading std deg", "%.2f"}, {"APE mean mm", "%.1f"}, {"APE max mm", "%.1f"}, {"RPE trans mm", "%.1f"},
                   {"RPE rot deg", "%.2f"}, {"bias x mm", "%.1f"}, {"bias y mm", "%.1f"}});
  for (const auto& r : results) {
    t.AddRow({r.robot, r.matched, 1000 * r.position_m.rmse, 1000 * r.position_m.std, r.heading_deg.rmse, r.heading_deg.std,
              1000 * r.position_m.mean, 1000 * r.position_m.max, 1000 * r.rpe_trans_m.rmse, r.rpe_rot_deg.rmse, 1000 * r.bias_x_m,
              1000 * r.bias_y_m});
  }
  return t.ToMarkdown();
}

std::string SelflocCsv(const std::vector<SelflocResult>& results) {
  report::Table t({{"robot"}, {"poses"}, {"unmatched"}, {"pos_rmse_m"}, {"pos_std_m"}, {"pos_mean_m"}, {"pos_median_m"}, {"pos_max_m"},
                   {"heading_rmse_deg"}, {"heading_std_deg"}, {"rpe_trans_rmse_m"}, {"rpe_rot_rmse_deg"}, {"bias_x_m"}, {"bias_y_m"}});
  for (const auto& r : results) {
    t.AddRow({r.robot, r.matched, r.unmatched, r.position_m.rmse, r.position_m.std, r.position_m.mean, r.position_m.median,
              r.position_m.max, r.heading_deg.rmse, r.heading_deg.std, r.rpe_trans_m.rmse, r.rpe_rot_deg.rmse, r.bias_x_m, r.bias_y_m});
  }
  return t.ToCsv();
}

}  // namespace birdseye::eval
