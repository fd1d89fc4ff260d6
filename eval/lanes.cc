#include "eval/lanes.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/geometry/polyline.h"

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
  r.offset_m = Summarise(offsets);
  return r;
}

std::string LanesMarkdown(const std::vector<LaneResult>& results) {
  std::ostringstream s;
  s << "| robot | lane | inside s | inside % | offset mean mm | offset std mm | max abs offset mm | avg speed m/s | path m |\n";
  s << "|---|---|---|---|---|---|---|---|---|\n";
  char row[400];
  for (const auto& r : results) {
    std::snprintf(row, sizeof(row), "| %s | %s | %.2f | %.1f | %.1f | %.1f | %.1f | %.3f | %.2f |\n", r.robot.c_str(), r.lane.c_str(),
                  r.inside_s, r.duration_s > 0 ? 100 * r.inside_s / r.duration_s : 0.0, 1000 * r.offset_m.mean,
                  1000 * r.offset_m.std, 1000 * r.max_abs_offset_m, r.average_speed, r.path_length_m);
    s << row;
  }
  return s.str();
}

std::string LanesCsv(const std::vector<LaneResult>& results) {
  std::ostringstream s;
  s << "robot,lane,duration_s,inside_s,offset_mean_m,offset_std_m,max_abs_offset_m,average_speed_mps,path_length_m\n";
  s.precision(9);
  for (const auto& r : results) {
    s << r.robot << "," << r.lane << "," << r.duration_s << "," << r.inside_s << "," << r.offset_m.mean << "," << r.offset_m.std
      << "," << r.max_abs_offset_m << "," << r.average_speed << "," << r.path_length_m << "\n";
  }
  return s.str();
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
  r.deviation_m = Summarise(all);
  r.turn_deviation_m = Summarise(turns);
  r.turn_poses = turns.size();
  return r;
}

std::string PathsMarkdown(const std::vector<PathResult>& results) {
  std::ostringstream s;
  s << "Deviation from the reference path, mm\n\n";
  s << "| robot | reference | poses | mean | RMS | max | turn poses | turn mean | turn RMS | turn max |\n";
  s << "|---|---|---|---|---|---|---|---|---|---|\n";
  char row[400];
  for (const auto& r : results) {
    std::snprintf(row, sizeof(row), "| %s | %s | %zu | %.1f | %.1f | %.1f | %zu | %.1f | %.1f | %.1f |\n", r.robot.c_str(),
                  r.reference.c_str(), r.deviation_m.n, 1000 * r.deviation_m.mean, 1000 * r.deviation_m.rmse, 1000 * r.deviation_m.max,
                  r.turn_poses, 1000 * r.turn_deviation_m.mean, 1000 * r.turn_deviation_m.rmse, 1000 * r.turn_deviation_m.max);
    s << row;
  }
  return s.str();
}

std::string PathsCsv(const std::vector<PathResult>& results) {
  std::ostringstream s;
  s.precision(9);
  s << "robot,reference,poses,mean_m,rms_m,max_m,turn_poses,turn_mean_m,turn_rms_m,turn_max_m\n";
  for (const auto& r : results) {
    s << r.robot << "," << r.reference << "," << r.deviation_m.n << "," << r.deviation_m.mean << "," << r.deviation_m.rmse << ","
      << r.deviation_m.max << "," << r.turn_poses << "," << r.turn_deviation_m.mean << "," << r.turn_deviation_m.rmse << ","
      << r.turn_deviation_m.max << "\n";
  }
  return s.str();
}

}  // namespace birdseye::eval
