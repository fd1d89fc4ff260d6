#include "aggregator/aggregator.h"
#include "core/geometry/polyline.h"
#include "core/util/config_error.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <spdlog/fmt/fmt.h>

namespace birdseye::aggregator {

bool AggregatorOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!tracker.Check(why) || !field_events.Check(why)) return false;
  if (!(stale_after_s > 0)) return fail("--stale-after must be > 0 s");
  if (!(coast_after_s > 0)) return fail("--coast-after must be > 0 s");
  if (!(lost_after_s > coast_after_s)) return fail("--lost-after must be > --coast-after (s)");
  if (!(confirm_updates >= 1)) return fail("--confirm-updates must be >= 1");
  if (!(zone_memory_s >= 0)) return fail("--zone-memory must be >= 0 s");
  if (!(moved_threshold_mm > 0)) return fail("--moved-threshold must be > 0 mm");
  if (!(degraded_weight >= 1 && degraded_weight <= 1e6)) return fail("--degraded-weight must be within 1..1e6 (variance factor)");
  if (!(zone_forget_s > stale_after_s && zone_forget_s <= 1e6)) return fail("--zone-forget must be within (--stale-after, 1e6] s");
  if (!(view_margin_m >= 0 && view_margin_m <= 1000)) return fail("--view-margin must be within 0..1000 m");
  if (!(zone_conflict_m >= 0 && zone_conflict_m <= 1000)) return fail("--zone-conflict must be within 0..1000 m (0: off)");
  return true;
}

Aggregator::Aggregator(const field::FieldLayout& layout, const AggregatorOptions& options)
    : layout_(layout), options_(options), field_events_(layout, options.field_events) {
  if (!options.Check()) std::abort();
  for (const auto& t : layout_.floor_tags) views_ = views_ || t.surveyed;
  views_ = views_ || !layout_.landmarks.empty();
}

void Aggregator::LearnView(ZoneInfo* zone, const std::vector<int>& known_tags) const {
  if (!views_) return;
  bool grew = false;
  for (const int id : known_tags) {
    if (zone->view_tags.count(id) || !layout_.KnownTagCorners(id)) continue;  // ids of no layout tag never grow the set
    zone->view_tags.insert(id);
    grew = true;
  }
  if (!grew) return;
  // Convex hull of every corner (monotone chain), counter-clockwise.
  std::vector<Eigen::Vector2d> points;
  for (const int id : zone->view_tags) {
    const auto corners = layout_.KnownTagCorners(id);
    for (const auto& c : *corners) points.emplace_back(c.x(), c.y());
  }
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k > 1 ? k - 1 : k);
  zone->view = std::move(hull);
}

bool Aggregator::InView(const ZoneInfo& zone, const Eigen::Vector2d& p) const {
  if (!views_) return true;
  if (zone.view.empty()) return false;
  if (zone.view.size() >= 3 && geometry::InsidePolygon(p, zone.view)) return true;
  std::vector<Eigen::Vector2d> outline = zone.view;
  outline.push_back(zone.view.front());
  return geometry::ProjectOntoPolyline(p, outline).distance <= options_.view_margin_m;
}

void Aggregator::ForgetZones(int64_t now_ns) {
  for (auto it = zones_.begin(); it != zones_.end();) {
    if ((now_ns - it->second.last_heard_ns) * 1e-9 <= options_.zone_forget_s) {
      ++it;
      continue;
    }
    for (auto& entry : tracks_) {
      entry.second.zone_last_seen.erase(it->first);
      entry.second.zone_last_xy.erase(it->first);
    }
    ++stats_.zones_forgotten;
    it = zones_.erase(it);
  }
}

void Aggregator::SetClockOffset(const std::string& node_id, int64_t offset_ns) {
  zones_[node_id].clock_offset_ns = offset_ns;
}

std::vector<messages::Event> Aggregator::Feed(const messages::ZoneFrame& frame, int64_t receive_ns) {
  std::vector<messages::Event> events;
  ++stats_.frames;
  ZoneInfo& zone = zones_[frame.node_id];
  if (zone.frames == 0) zone.fps_window_start = receive_ns;
  zone.last_frame_ns = receive_ns;
  zone.last_heard_ns = receive_ns;
  LearnView(&zone, frame.known_tags);
  ++zone.frames;
  ++zone.fps_window_frames;
  const double window = (receive_ns - zone.fps_window_start) * 1e-9;
  if (window >= 1.0) {
    zone.fps = zone.fps_window_frames / window;
    zone.fps_window_start = receive_ns;
    zone.fps_window_frames = 0;
  }
  const int64_t t = frame.t_capture_ns + zone.clock_offset_ns;
  const double alpha = zone.frames == 1 ? 1.0 : 1.0 / 30;
  zone.capture_to_aggregator_ms += alpha * ((receive_ns - t) * 1e-6 - zone.capture_to_aggregator_ms);
  if (frame.t_sent_ns != 0) {
    zone.transport_ms += alpha * ((receive_ns - frame.t_sent_ns - zone.clock_offset_ns) * 1e-6 - zone.transport_ms);
  }
  std::vector<std::pair<std::string, int64_t>> updated;  // robot, the instant it was fused at
  for (const auto& d : frame.detections) {
    ++stats_.detections;
    // Each detection at its own capture instant (rolling shutter, exposure), else the frame's.
    const int64_t t_own = d.t_capture_ns != 0 ? d.t_capture_ns + zone.clock_offset_ns : t;
    const field::Robot* robot = layout_.FindRobot(d.tag);
    if (!robot) {
      ++stats_.unknown_robot;
      continue;
    }
    if (!InView(zone, Eigen::Vector2d(d.x, d.y))) {
      // Not where this zone can see: a name alone never makes or moves a track.
      ++stats_.outside_view;
      continue;
    }
    if (const auto existing = tracks_.find(robot->name); existing != tracks_.end() && options_.zone_conflict_m > 0) {
      const RobotTrack& known = existing->second;
      const auto primary_seen = known.zone_last_seen.find(known.primary_zone);
      if (known.primary_zone != frame.node_id && primary_seen != known.zone_last_seen.end() &&
          std::abs(t_own - primary_seen->second) * 1e-9 <= options_.zone_memory_s) {
        // The primary zone sees the robot now: where it saw it, moved on at the track's velocity.
        Tracker::Vec x;
        Tracker::Mat cov;
        known.filter.PredictTo(known.filter.last_time_ns(), &x, &cov);
        const double dt = (t_own - primary_seen->second) * 1e-9;
        const Eigen::Vector2d expected = known.zone_last_xy.at(known.primary_zone) + Eigen::Vector2d(x[3], x[4]) * dt;
        if ((Eigen::Vector2d(d.x, d.y) - expected).norm() > options_.zone_conflict_m) {
          ++stats_.zone_conflict;
          continue;
        }
      }
    }
    auto [it, fresh] = tracks_.try_emplace(robot->name);
    RobotTrack& track = it->second;
    if (fresh) {
      track.robot = robot->name;
      track.tag = robot->tag;
      track.filter = Tracker(options_.tracker);
      events.push_back({receive_ns, messages::EventKind::kTrackNew, robot->name, "first seen by " + frame.node_id});
    }
    Measurement m;
    m.t_ns = t_own;
    m.x = d.x;
    m.y = d.y;
    m.yaw = d.yaw;
    m.cov_xy = d.cov_xy;
    m.yaw_var = d.yaw_var;
    m.zone = frame.node_id;
    if (zone.degraded) {
      // A moved camera's poses are off by about its floor drift: trusted less until it settles.
      m.cov_xy *= options_.degraded_weight;
      m.yaw_var *= options_.degraded_weight;
    }
    const UpdateResult r = track.filter.Add(m);
    switch (r) {
      case UpdateResult::kApplied: ++stats_.applied; break;
      case UpdateResult::kDownWeighted: ++stats_.applied; ++stats_.down_weighted; break;
      case UpdateResult::kRejected: ++stats_.rejected; continue;
      case UpdateResult::kTooLate: ++stats_.too_late; continue;
    }
    updated.emplace_back(robot->name, t_own);
    if (t_own >= track.zone_last_seen[frame.node_id]) {
      track.zone_last_seen[frame.node_id] = t_own;
      track.zone_last_xy[frame.node_id] = Eigen::Vector2d(d.x, d.y);
    }
    track.last_seen_ns = std::max(track.last_seen_ns, t_own);
    track.lost_reported = false;
    // Hand-over: the primary zone changes once it has not seen the robot for zone_memory_s.
    if (track.primary_zone.empty()) {
      track.primary_zone = frame.node_id;
    } else if (track.primary_zone != frame.node_id) {
      const int64_t primary_seen = track.zone_last_seen[track.primary_zone];
      if ((t_own - primary_seen) * 1e-9 > options_.zone_memory_s) {
        ++stats_.handovers;
        events.push_back({receive_ns, messages::EventKind::kHandover, robot->name, track.primary_zone + " -> " + frame.node_id});
        track.primary_zone = frame.node_id;
      }
    }
  }
  // Field events from the fused poses at the capture instant (confirmed tracks only).
  for (const auto& [name, t_own] : updated) {
    const RobotTrack& track = tracks_.at(name);
    if (track.filter.updates() < static_cast<uint64_t>(options_.confirm_updates)) continue;
    // A late frame's instant is older than what field events have seen already: events follow
    // the in-order poses only.
    if (t_own < track.filter.last_time_ns()) continue;
    Tracker::Vec x;
    Tracker::Mat cov;
    track.filter.PredictTo(t_own, &x, &cov);
    auto more = field_events_.Observe(name, t_own, x[0], x[1]);
    stats_.field_events += more.size();
    events.insert(events.end(), more.begin(), more.end());
  }
  return events;
}

std::vector<messages::Event> Aggregator::FeedStatus(const messages::NodeStatus& status, int64_t receive_ns) {
  std::vector<messages::Event> events;
  ZoneInfo& zone = zones_[status.node_id];
  zone.last_heard_ns = receive_ns;
  zone.calibration_id = status.calibration_id;
  if (!status.config_error.empty() && status.config_error != zone.config_error) {
    events.push_back({receive_ns, messages::EventKind::kConfigRefused, status.node_id, status.config_error});
  }
  if (!status.site_revision.empty() && status.site_revision != zone.site_revision) {
    events.push_back({receive_ns, messages::EventKind::kConfigApplied, status.node_id, status.site_revision});
  }
  zone.site_revision = status.site_revision;
  CheckMoved(&zone, status, receive_ns, &events);
  zone.drift_mm = status.drift_mm;
  zone.drift_floor_mm = status.drift_floor_mm;
  zone.drift_px = status.drift_px;
  zone.config_error = status.config_error;
  return events;
}

void Aggregator::CheckMoved(ZoneInfo* zone, const messages::NodeStatus& s, int64_t receive_ns, std::vector<messages::Event>* events) {
  using messages::EventKind;
  auto event = [&](EventKind kind, double value, std::string detail) {
    messages::Event e{receive_ns, kind, s.node_id, std::move(detail)};
    e.value = value;
    events->push_back(e);
  };
  const auto figures = [&] {
    return fmt::format("floor drift {:.2f} mm (threshold {} mm), camera centre {:.2f} mm, floor tags {:.2f} px over {} tags",
                       s.drift_floor_mm, options_.moved_threshold_mm, s.drift_mm, s.drift_px, s.drift_tags);
  };
  auto settle = [&](const std::string& why) {
    zone->degraded = false;
    event(EventKind::kCameraSettled, s.drift_tags > 0 ? s.drift_floor_mm : 0, why);
  };
  if (zone->status_seen && s.reregistrations > zone->reregistrations) {
    // The node adopted a live pose: its drift is measured against that one from now on.
    event(EventKind::kCameraReregistered, zone->drift_floor_mm,
          fmt::format("the node adopted a live pose (re-registration {}, calibration {}); floor drift before {:.2f} mm",
                      s.reregistrations, s.calibration_id, zone->drift_floor_mm));
    if (zone->degraded) settle("re-registered (calibration " + s.calibration_id + ")");
    zone->over_threshold = zone->under_half = 0;
  }
  zone->status_seen = true;
  zone->reregistrations = s.reregistrations;
  const bool measured = s.drift_tags > 0;
  const bool over = measured && s.drift_floor_mm > options_.moved_threshold_mm;
  const bool under = measured && s.drift_floor_mm < options_.moved_threshold_mm / 2;
  zone->over_threshold = over ? zone->over_threshold + 1 : 0;
  zone->under_half = under ? zone->under_half + 1 : 0;
  if (!zone->degraded && zone->over_threshold >= 2) {
    zone->degraded = true;
    event(EventKind::kCameraMoved, s.drift_floor_mm, figures() + fmt::format("; its measurements weigh 1/{}", options_.degraded_weight));
  } else if (zone->degraded && zone->under_half >= 2) {
    settle(figures());
  }
}

std::optional<messages::Track> Aggregator::MakeTrack(const RobotTrack& t, int64_t now_ns) const {
  Tracker::Vec x;
  Tracker::Mat p;
  if (!t.filter.StateAt(now_ns, &x, &p)) return std::nullopt;
  messages::Track out;
  out.robot = t.robot;
  out.tag = t.tag;
  out.x = x[0];
  out.y = x[1];
  out.yaw = x[2];
  out.vx = x[3];
  out.vy = x[4];
  out.yaw_rate = x[5];
  out.cov_xy = p.topLeftCorner<2, 2>();
  out.yaw_var = p(2, 2);
  out.last_seen_ns = t.last_seen_ns;
  const double age = (now_ns - t.last_seen_ns) * 1e-9;
  if (age > options_.lost_after_s) out.state = messages::TrackState::kLost;
  else if (age > options_.coast_after_s) out.state = messages::TrackState::kCoasting;
  else if (t.filter.updates() >= static_cast<uint64_t>(options_.confirm_updates)) out.state = messages::TrackState::kConfirmed;
  else out.state = messages::TrackState::kTentative;
  for (const auto& [zone, seen] : t.zone_last_seen) {
    if ((t.last_seen_ns - seen) * 1e-9 <= options_.zone_memory_s) out.zones.push_back(zone);
  }
  return out;
}

int64_t Aggregator::ToAggregatorTime(const std::string& node_id, int64_t node_ns) const {
  const auto it = zones_.find(node_id);
  return node_ns + (it == zones_.end() ? 0 : it->second.clock_offset_ns);
}

bool Aggregator::TrackAt(const std::string& robot, int64_t now_ns, messages::Track* out) const {
  const auto it = tracks_.find(robot);
  if (it == tracks_.end()) return false;
  auto track = MakeTrack(it->second, now_ns);
  if (!track) return false;
  *out = std::move(*track);
  return true;
}

messages::WorldState Aggregator::Tick(int64_t now_ns, std::vector<messages::Event>* events) {
  ForgetZones(now_ns);
  messages::WorldState w;
  w.t_ns = now_ns;
  w.seq = seq_++;
  for (auto& [name, t] : tracks_) {
    // A tick older than every kept state (capture times ahead of this clock by more than the
    // reorder window) gets the newest state.
    auto track = MakeTrack(t, now_ns);
    w.tracks.push_back(track ? std::move(*track) : *MakeTrack(t, t.filter.last_time_ns()));
    if (w.tracks.back().state == messages::TrackState::kLost && !t.lost_reported) {
      t.lost_reported = true;
      if (events) events->push_back({now_ns, messages::EventKind::kTrackLost, name, fmt::format("not seen for {:.1f} s", options_.lost_after_s)});
    }
  }
  for (auto& [id, z] : zones_) {
    const bool stale = z.frames == 0 || (now_ns - z.last_frame_ns) * 1e-9 > options_.stale_after_s;
    if (stale != z.stale && events) {
      events->push_back({now_ns, stale ? messages::EventKind::kZoneStale : messages::EventKind::kZoneBack, id,
                         stale ? fmt::format("no frame for {:.1f} s", options_.stale_after_s) : "frames again"});
    }
    z.stale = stale;
    if (stale) z.fps = 0;
    messages::ZoneHealth& h = w.zones.emplace_back();
    h.node_id = id;
    h.stale = stale;
    h.fps = z.fps;
    h.last_frame_ns = z.last_frame_ns;
    h.clock_offset_ns = z.clock_offset_ns;
    h.calibration_id = z.calibration_id;
    h.frames = z.frames;
    h.capture_to_aggregator_ms = z.capture_to_aggregator_ms;
    h.transport_ms = z.transport_ms;
    h.degraded = z.degraded;
    h.drift_mm = z.drift_mm;
    h.drift_floor_mm = z.drift_floor_mm;
    h.drift_px = z.drift_px;
    h.config_error = z.config_error;
  }
  return w;
}

}  // namespace birdseye::aggregator
