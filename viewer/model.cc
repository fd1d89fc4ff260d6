#include "viewer/model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/polyline.h"
#include "core/geometry/pose.h"

namespace birdseye::viewer {

std::vector<Eigen::Vector2d> ZoneFootprint(const vision::Zone& zone, int n) {
  const auto& c = zone.camera;
  std::vector<Eigen::Vector2d> border;
  const double w = c.width - 1, h = c.height - 1;
  // Image border clockwise on screen: top, right, bottom, left.
  for (int i = 0; i < n; ++i) border.emplace_back(w * i / n, 0);
  for (int i = 0; i < n; ++i) border.emplace_back(w, h * i / n);
  for (int i = 0; i < n; ++i) border.emplace_back(w - w * i / n, h);
  for (int i = 0; i < n; ++i) border.emplace_back(0, h - h * i / n);
  std::vector<Eigen::Vector2d> out;
  for (const auto& px : border) {
    const auto nrm = c.Undistort(px);
    if (!nrm) continue;
    const geometry::Ray ray{zone.polygon_from_camera.translation(),
                            zone.polygon_from_camera.linear() * Eigen::Vector3d(nrm->x(), nrm->y(), 1)};
    if (const auto hit = geometry::IntersectHorizontalPlane(ray, 0.0)) out.emplace_back(hit->x(), hit->y());
  }
  // Make it counter-clockwise seen from above (shoelace sign).
  double area = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const auto& a = out[i];
    const auto& b = out[(i + 1) % out.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  if (area < 0) std::reverse(out.begin(), out.end());
  return out;
}

double DistanceToPolyline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& line) {
  return geometry::ProjectOntoPolyline(p, line).distance;
}

Model::Model(field::FieldLayout layout, double trail_seconds) : layout_(std::move(layout)), trail_seconds_(trail_seconds) {}

void Model::AddZone(const vision::Zone& zone) { footprints_[zone.name] = ZoneFootprint(zone); }

void Model::Feed(const messages::WorldState& s) {
  state_ = s;
  for (const auto& t : s.tracks) {
    if (t.state == messages::TrackState::kLost) continue;
    auto& trail = trails_[t.robot];
    trail.push_back({s.t_ns, t.x, t.y});
    while (!trail.empty() && (s.t_ns - trail.front().t_ns) * 1e-9 > trail_seconds_) trail.pop_front();
    auto& f = figures_[t.robot];
    if (!f.has_last) {
      f.first_ns = s.t_ns;
    } else {
      f.distance += std::hypot(t.x - f.last_x, t.y - f.last_y);
      bool in_lane = false;
      for (const auto& lane : layout_.lanes) {
        in_lane |= DistanceToPolyline({t.x, t.y}, lane.centre) <= lane.width / 2;
      }
      if (in_lane) f.in_lane_s += (s.t_ns - f.last_ns) * 1e-9;
    }
    f.has_last = true;
    f.last_x = t.x;
    f.last_y = t.y;
    f.last_ns = s.t_ns;
  }
}

void Model::AddEvent(const messages::Event& e) {
  events_.push_back(e);
  while (events_.size() > 50) events_.pop_front();
}

void Model::AddBelief(const messages::Belief& b) {
  auto [it, fresh] = beliefs_.try_emplace(b.robot, b);
  if (!fresh && b.Time() >= it->second.Time()) it->second = b;
}

std::vector<messages::Belief> Model::CurrentBeliefs(double max_age_s) const {
  std::vector<messages::Belief> out;
  for (const auto& [_, b] : beliefs_) {
    const double age = (state_.t_ns - b.Time()) * 1e-9;
    if (age <= max_age_s && age >= -max_age_s) out.push_back(b);
  }
  return out;
}

void Model::Reset() {
  state_ = {};
  trails_.clear();
  events_.clear();
  beliefs_.clear();
  figures_.clear();
}

double Model::distance_m(const std::string& robot) const {
  const auto it = figures_.find(robot);
  return it == figures_.end() ? 0 : it->second.distance;
}

double Model::time_in_lane(const std::string& robot) const {
  const auto it = figures_.find(robot);
  if (it == figures_.end()) return 0;
  const double dt = (it->second.last_ns - it->second.first_ns) * 1e-9;
  return dt > 0 ? it->second.in_lane_s / dt : 0;
}

double Model::average_speed(const std::string& robot) const {
  const auto it = figures_.find(robot);
  if (it == figures_.end()) return 0;
  const double dt = (it->second.last_ns - it->second.first_ns) * 1e-9;
  return dt > 0 ? it->second.distance / dt : 0;
}

}  // namespace birdseye::viewer
