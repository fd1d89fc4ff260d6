#include "aggregator/field_events.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/geometry/polyline.h"
#include "core/util/config_error.h"

namespace birdseye::aggregator {

bool FieldEventOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(contact_hysteresis_m >= 0)) return fail("--contact-hysteresis must be >= 0 m");
  if (!(max_pose_age_s >= 0)) return fail("--max-pose-age must be >= 0 s");
  if (!(max_step_s > 0)) return fail("--max-step must be > 0 s");
  return true;
}

FieldEvents::FieldEvents(const field::FieldLayout& layout, const FieldEventOptions& options) : layout_(layout), options_(options) {
  double largest = 0;
  for (const auto& r : layout_.robots) {
    robots_[IndexOf(r.name)].radius = r.radius;
    largest = std::max(largest, r.radius);
  }
  cell_size_ = std::max(0.05, 2 * largest + options_.contact_hysteresis_m);
}

size_t FieldEvents::IndexOf(const std::string& robot) {
  const auto [it, fresh] = index_.try_emplace(robot, robots_.size());
  if (fresh) robots_.push_back(RobotState{robot});
  return it->second;
}

std::pair<int, int> FieldEvents::CellOf(const Eigen::Vector2d& p) const {
  return {static_cast<int>(std::floor(p.x() / cell_size_)), static_cast<int>(std::floor(p.y() / cell_size_))};
}

std::vector<messages::Event> FieldEvents::Observe(const std::string& robot, int64_t t_ns, double x, double y) {
  std::vector<messages::Event> out;
  const size_t me_index = IndexOf(robot);
  RobotState& me = robots_[me_index];  // robots_ does not grow below: the reference stays valid
  if (me.known && t_ns <= me.t_ns) return out;
  const Eigen::Vector2d p(x, y);
  char text[200];
  // Lines: the step from the previous pose.
  if (me.known && (t_ns - me.t_ns) * 1e-9 <= options_.max_step_s) {
    for (const auto& line : layout_.lines) {
      double s = 0;
      int side = 0;
      if (!geometry::SegmentsCross(me.p, p, line.a, line.b, &s, &side)) continue;
      const int64_t at = me.t_ns + static_cast<int64_t>(std::llround(s * (t_ns - me.t_ns)));
      std::snprintf(text, sizeof(text), "crossed %s %s", line.name.c_str(), side > 0 ? "right to left" : "left to right");
      out.push_back({at, messages::EventKind::kLineCross, robot, text, line.name, static_cast<double>(side)});
    }
  }
  // Regions.
  for (const auto& region : layout_.regions) {
    const bool inside = geometry::InsidePolygon(p, region.outline);
    const auto it = me.inside_since.find(region.name);
    if (inside && it == me.inside_since.end()) {
      me.inside_since[region.name] = t_ns;
      out.push_back({t_ns, messages::EventKind::kRegionEnter, robot, "entered " + region.name, region.name, 0});
    } else if (!inside && it != me.inside_since.end()) {
      const double spent = (t_ns - it->second) * 1e-9;
      me.time_in[region.name] += spent;
      me.inside_since.erase(it);
      std::snprintf(text, sizeof(text), "left %s after %.2f s", region.name.c_str(), spent);
      out.push_back({t_ns, messages::EventKind::kRegionLeave, robot, text, region.name, spent});
    }
  }
  // Footprints: the robot moves to its grid cell, then meets its neighbours' (3 x 3 cells) and
  // the robots it was touching.
  const bool placed = me.known;
  me.known = true;
  me.t_ns = t_ns;
  me.p = p;
  if (!(me.radius > 0)) return out;
  const auto cell = CellOf(p);
  if (!placed || cell != me.cell) {
    if (placed) {
      auto& v = grid_[me.cell];
      v.erase(std::remove(v.begin(), v.end(), me_index), v.end());
    }
    grid_[cell].push_back(me_index);
    me.cell = cell;
  }
  std::vector<size_t> candidates;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      const auto it = grid_.find({cell.first + dx, cell.second + dy});
      if (it != grid_.end()) candidates.insert(candidates.end(), it->second.begin(), it->second.end());
    }
  }
  for (const auto& name : me.touching) {
    const auto o = index_.find(name);
    if (o == index_.end()) continue;
    const auto& other_cell = robots_[o->second].cell;
    if (std::abs(other_cell.first - cell.first) + std::abs(other_cell.second - cell.second) > 2) {
      candidates.push_back(o->second);  // moved out of the neighbourhood: ends below
    }
  }
  for (const size_t other_index : candidates) {
    RobotState& other = robots_[other_index];
    const std::string& name = other.name;
    if (other_index == me_index || !other.known || !(other.radius > 0)) continue;
    const double d = (other.p - p).norm(), touch = me.radius + other.radius;
    const bool fresh = std::abs(t_ns - other.t_ns) * 1e-9 <= options_.max_pose_age_s;
    const bool was = me.touching.count(name) > 0;
    if (!was && fresh && d <= touch) {
      me.touching.insert(name);
      other.touching.insert(robot);
      std::snprintf(text, sizeof(text), "%s touches %s (centres %.3f m apart)", robot.c_str(), name.c_str(), d);
      out.push_back({t_ns, messages::EventKind::kContact, robot, text, name, d});
    } else if (was && (!fresh || d > touch + options_.contact_hysteresis_m)) {
      me.touching.erase(name);
      other.touching.erase(robot);
      std::snprintf(text, sizeof(text), "%s and %s apart (centres %.3f m)", robot.c_str(), name.c_str(), d);
      out.push_back({t_ns, messages::EventKind::kContactEnd, robot, text, name, d});
    }
  }
  return out;
}

double FieldEvents::TimeInRegion(const std::string& robot, const std::string& region, int64_t now_ns) const {
  const auto r = index_.find(robot);
  if (r == index_.end()) return 0;
  const RobotState& state = robots_[r->second];
  double t = 0;
  if (const auto c = state.time_in.find(region); c != state.time_in.end()) t += c->second;
  if (const auto o = state.inside_since.find(region); o != state.inside_since.end()) t += (now_ns - o->second) * 1e-9;
  return t;
}

}  // namespace birdseye::aggregator
