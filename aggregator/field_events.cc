#include "aggregator/field_events.h"

#include <cmath>
#include <cstdio>

#include "core/geometry/polyline.h"

namespace birdseye::aggregator {

FieldEvents::FieldEvents(const field::FieldLayout& layout, const FieldEventOptions& options) : layout_(layout), options_(options) {
  for (const auto& r : layout_.robots) robots_[r.name].radius = r.radius;
}

std::vector<world::Event> FieldEvents::Observe(const std::string& robot, int64_t t_ns, double x, double y) {
  std::vector<world::Event> out;
  auto& me = robots_[robot];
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
      out.push_back({at, "line_cross", robot, text, line.name, static_cast<double>(side)});
    }
  }
  // Regions.
  for (const auto& region : layout_.regions) {
    const bool inside = geometry::InsidePolygon(p, region.outline);
    const auto it = me.inside_since.find(region.name);
    if (inside && it == me.inside_since.end()) {
      me.inside_since[region.name] = t_ns;
      out.push_back({t_ns, "region_enter", robot, "entered " + region.name, region.name, 0});
    } else if (!inside && it != me.inside_since.end()) {
      const double spent = (t_ns - it->second) * 1e-9;
      me.time_in[region.name] += spent;
      me.inside_since.erase(it);
      std::snprintf(text, sizeof(text), "left %s after %.2f s", region.name.c_str(), spent);
      out.push_back({t_ns, "region_leave", robot, text, region.name, spent});
    }
  }
  me.known = true;
  me.t_ns = t_ns;
  me.p = p;
  // Footprints.
  if (me.radius > 0) {
    for (const auto& [name, other] : robots_) {
      if (name == robot || !other.known || !(other.radius > 0)) continue;
      const auto key = robot < name ? std::make_pair(robot, name) : std::make_pair(name, robot);
      const double d = (other.p - p).norm(), touch = me.radius + other.radius;
      const bool fresh = std::abs(t_ns - other.t_ns) * 1e-9 <= options_.max_pose_age_s;
      const bool was = contacts_.count(key) > 0;
      if (!was && fresh && d <= touch) {
        contacts_.insert(key);
        std::snprintf(text, sizeof(text), "%s touches %s (centres %.3f m apart)", robot.c_str(), name.c_str(), d);
        out.push_back({t_ns, "contact", robot, text, name, d});
      } else if (was && (!fresh || d > touch + options_.contact_hysteresis_m)) {
        contacts_.erase(key);
        std::snprintf(text, sizeof(text), "%s and %s apart (centres %.3f m)", robot.c_str(), name.c_str(), d);
        out.push_back({t_ns, "contact_end", robot, text, name, d});
      }
    }
  }
  return out;
}

double FieldEvents::TimeInRegion(const std::string& robot, const std::string& region, int64_t now_ns) const {
  const auto r = robots_.find(robot);
  if (r == robots_.end()) return 0;
  double t = 0;
  if (const auto c = r->second.time_in.find(region); c != r->second.time_in.end()) t += c->second;
  if (const auto o = r->second.inside_since.find(region); o != r->second.inside_since.end()) t += (now_ns - o->second) * 1e-9;
  return t;
}

}  // namespace birdseye::aggregator
