#include "aggregator/aggregator.h"
#include "core/util/config_error.h"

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
  return true;
}

Aggregator::Aggregator(const field::FieldLayout& layout, const AggregatorOptions& options)
    : layout_(layout), options_(options), field_events_(layout, options.field_events) {
  if (!options.Check()) std::abort();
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
  std::vector<std::string> updated;
  for (const auto& d : frame.detections) {
    ++stats_.detections;
    const field::Robot* robot = layout_.FindRobot(d.tag);
    if (!robot) {
      ++stats_.unknown_robot;
      continue;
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
    m.t_ns = t;
    m.x = d.x;
    m.y = d.y;
    m.yaw = d.yaw;
    m.cov_xy = d.cov_xy;
    m.yaw_var = d.yaw_var;
    m.zone = frame.node_id;
    const UpdateResult r = track.filter.Add(m);
    switch (r) {
      case UpdateResult::kApplied: ++stats_.applied; break;
      case UpdateResult::kDownWeighted: ++stats_.applied; ++stats_.down_weighted; break;
      case UpdateResult::kRejected: ++stats_.rejected; continue;
      case UpdateResult::kTooLate: ++stats_.too_late; continue;
    }
    updated.push_back(robot->name);
    track.zone_last_seen[frame.node_id] = std::max(track.zone_last_seen[frame.node_id], t);
    track.last_seen_ns = std::max(track.last_seen_ns, t);
    track.lost_reported = false;
    // Hand-over: the primary zone changes once it has not seen the robot for zone_memory_s.
    if (track.primary_zone.empty()) {
      track.primary_zone = frame.node_id;
    } else if (track.primary_zone != frame.node_id) {
      const int64_t primary_seen = track.zone_last_seen[track.primary_zone];
      if ((t - primary_seen) * 1e-9 > options_.zone_memory_s) {
        ++stats_.handovers;
        events.push_back({receive_ns, messages::EventKind::kHandover, robot->name, track.primary_zone + " -> " + frame.node_id});
        track.primary_zone = frame.node_id;
      }
    }
  }
  // Field events from the fused poses at the capture instant (confirmed tracks only).
  for (const auto& name : updated) {
    const RobotTrack& track = tracks_.at(name);
    if (track.filter.updates() < static_cast<uint64_t>(options_.confirm_updates)) continue;
    Tracker::Vec x;
    Tracker::Mat cov;
    track.filter.PredictTo(std::max(t, track.filter.last_time_ns()), &x, &cov);
    auto more = field_events_.Observe(name, t, x[0], x[1]);
    stats_.field_events += more.size();
    events.insert(events.end(), more.begin(), more.end());
  }
  return events;
}

void Aggregator::FeedStatus(const messages::NodeStatus& status, int64_t receive_ns) {
  ZoneInfo& zone = zones_[status.node_id];
  zone.calibration_id = status.calibration_id;
}

messages::Track Aggregator::MakeTrack(const RobotTrack& t, int64_t now_ns) const {
  Tracker::Vec x;
  Tracker::Mat p;
  t.filter.PredictTo(std::max(now_ns, t.filter.last_time_ns()), &x, &p);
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
  *out = MakeTrack(it->second, now_ns);
  return true;
}

messages::WorldState Aggregator::Tick(int64_t now_ns, std::vector<messages::Event>* events) {
  messages::WorldState w;
  w.t_ns = now_ns;
  w.seq = seq_++;
  for (auto& [name, t] : tracks_) {
    w.tracks.push_back(MakeTrack(t, now_ns));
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
  }
  return w;
}

}  // namespace birdseye::aggregator
