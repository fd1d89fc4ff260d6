#include "eval/lanes.h"

#include <cmath>

#include "core/geometry/polyline.h"
#include "core/report/table.h"

namespace birdseye::eval {

LaneResult EvaluateLane(const std::string& robot, const std::vector<Pose2>& tr, const field::Lane& lane) {
  LaneResult r;
  r.robot = robot;
  r.lane = lane.name;
  std::vector<double> offsets;
  for (size_t i = 0; i < tr.size(); ++i) {
    const auto p = geometry::ProjectOntoPolyline({tr[i].x, tr[i].y}, lane.centre);
    const bool inside = std::abs(p.signed_offset) <= lane.width / 2;
    if (inside) {
      offsets.push_back(p.signed_offset);
      r.max_abs_offset_m = std::max(r.max_abs_offset_m, std::abs(p.signed_offset));
    }
    if (i + 1 < tr.size()) {
      const double dt = tr[i + 1].t - tr[i].t;
      if (inside) r.inside_s += dt;
      r.path_length_m += std::hypot(tr[i + 1].x - tr[i].x, tr[i + 1].y - tr[i].y);
    }
  }
  if (tr.size() > 1) r.duration_s = tr.back().t - tr.front().t;
  r.average_speed = r.duration_s > 0 ? r.path_length_m / r.duration_s : 0;
  // Signed statistics: Summarise works on values, so min/max/mean keep their signs.
  r.offset_m = util::Summarise(offsets);
  return r;
}

std::string LanesMarkdown(const std::vector<LaneResult>& results) {
  report::Table t({{"robot"}, {"lane"}, {"inside s", "%.2f"}, {"inside %", "%.1f"}, {"offset mean mm", "%.1f"}, {"offset std mm", "%.1f"},
                   {"max abs offset mm", "%.1f"}, {"avg speed m/s", "%.3f"}, {"path m", "%.2f"}});
  for (const auto& r : results) {
    t.AddRow({r.robot, r.lane, r.inside_s, r.duration_s > 0 ? 100 * r.inside_s / r.duration_s : 0.0, 1000 * r.offset_m.mean,
              1000 * r.offset_m.std, 1000 * r.max_abs_offset_m, r.average_speed, r.path_length_m});
  }
  return t.ToMarkdown();
}

std::string LanesCsv(const std::vector<LaneResult>& results) {
  report::Table t({{"robot"}, {"lane"}, {"duration_s"}, {"inside_s"}, {"offset_mean_m"}, {"offset_std_m"}, {"max_abs_offset_m"},
                   {"average_speed_mps"}, {"path_length_m"}});
  for (const auto& r : results) {
    t.AddRow({r.robot, r.lane, r.duration_s, r.inside_s, r.offset_m.mean, r.offset_m.std, r.max_abs_offset_m, r.average_speed,
              r.path_length_m});
  }
  return t.ToCsv();
}

bool PathOptions::Check(std::string* why) const {
  if (turn_curvature > 0 && std::isfinite(turn_curvature)) return true;
  if (why) *why = "--turn-curvature must be a positive curvature, rad/m";
  return false;
}

PathResult EvaluatePath(const std::string& robot, const std::vector<Pose2>& tr, const std::string& name,
                        const std::vector<Eigen::Vector2d>& ref, double turn_curvature) {
  PathResult r;
  r.robot = robot;
  r.reference = name;
  // Curvature at each reference vertex: turn angle over the mean length of its two segments.
  std::vector<bool> turning(ref.size() > 0 ? ref.size() - 1 : 0, false);  // per segment
  for (size_t i = 1; i + 1 < ref.size(); ++i) {
    const Eigen::Vector2d a = ref[i] - ref[i - 1], b = ref[i + 1] - ref[i];
    if (a.norm() < 1e-9 || b.norm() < 1e-9) continue;
    const double turn = std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)));
    if (turn / (0.5 * (a.norm() + b.norm())) > turn_curvature) turning[i - 1] = turning[i] = true;
  }
  std::vector<double> all, turns;
  for (const auto& p : tr) {
    const auto q = geometry::ProjectOntoPolyline({p.x, p.y}, ref);
    all.push_back(q.distance);
    if (q.segment < turning.size() && turning[q.segment]) turns.push_back(q.distance);
  }
  r.deviation_m = util::Summarise(all);
  r.turn_deviation_m = util::Summarise(turns);
  r.turn_poses = turns.size();
  return r;
}

std::string PathsMarkdown(const std::vector<PathResult>& results) {
  report::Table t({{"robot"}, {"reference"}, {"poses"}, {"mean", "%.1f"}, {"RMS", "%.1f"}, {"max", "%.1f"}, {"turn poses"},
                   {"turn mean", "%.1f"}, {"turn RMS", "%.1f"}, {"turn max", "%.1f"}});
  for (const auto& r : results) {
    t.AddRow({r.robot, r.reference, r.deviation_m.n, 1000 * r.deviation_m.mean, 1000 * r.deviation_m.rmse, 1000 * r.deviation_m.max,
              r.turn_poses, 1000 * r.turn_deviation_m.mean, 1000 * r.turn_deviation_m.rmse, 1000 * r.turn_deviation_m.max});
  }
  return "Deviation from the reference path, mm\n\n" + t.ToMarkdown();
}

std::string PathsCsv(const std::vector<PathResult>& results) {
  report::Table t({{"robot"}, {"reference"}, {"poses"}, {"mean_m"}, {"rms_m"}, {"max_m"}, {"turn_poses"}, {"turn_mean_m"},
                   {"turn_rms_m"}, {"turn_max_m"}});
  for (const auto& r : results) {
    t.AddRow({r.robot, r.reference, r.deviation_m.n, r.deviation_m.mean, r.deviation_m.rmse, r.deviation_m.max, r.turn_poses,
              r.turn_deviation_m.mean, r.turn_deviation_m.rmse, r.turn_deviation_m.max});
  }
  return t.ToCsv();
}

}  // namespace birdseye::eval
