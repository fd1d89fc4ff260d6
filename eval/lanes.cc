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

}  // namespace birdseye::eval
