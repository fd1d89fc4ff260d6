#include "aggregator/ingest_router.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include <spdlog/fmt/fmt.h>

#include "aggregator/access.h"
#include "core/record/recorder.h"
#include "core/util/logging.h"
#include "core/wire/foxglove.h"
#include "core/wire/wire.h"
#include "core/util/config_error.h"

namespace birdseye::aggregator {

bool IngestRouterOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(scene_rate_hz > 0 && scene_rate_hz <= 1000)) return fail("--scene-rate must be within (0, 1000] Hz");
  if (!(clock_warn_ms >= 0)) return fail("--clock-warn must be >= 0 ms");
  return limits.Check(why);
}

uint64_t RefusedTotal(const IngestSummary& s) {
  uint64_t n = 0;
  for (const auto& entry : s.refused) n += entry.second;
  return n;
}

IngestRouter::IngestRouter(const field::FieldLayout& layout, const AggregatorOptions& options,
                           const IngestRouterOptions& router_options, IngestSinks sinks)
    : layout_(layout),
      options_(router_options),
      sinks_(std::move(sinks)),
      aggregator_(layout, options),
      zone_forget_s_(options.zone_forget_s) {
  if (!router_options.Check()) std::abort();
}

void IngestRouter::Record(const std::string& topic, wire::SchemaId schema, int64_t t_ns, const std::string& bytes) {
  if (!sinks_.record) return;
  sinks_.record(topic, schema, t_ns, t_ns, bytes);
  ++summary_.recorded;
}

void IngestRouter::Publish(const std::string& topic, const std::string& bytes) {
  if (!sinks_.publish) return;
  sinks_.publish(topic, bytes);
  ++summary_.published;
}

void IngestRouter::EmitEvents(const std::vector<messages::Event>& events) {
  for (const auto& e : events) {
    BE_LOG_INFO("event {} {}: {}", messages::ToString(e.kind), e.subject, e.detail);
    const std::string bytes = wire::Encode(e);
    Publish(wire::kTopicEvent, bytes);
    Record(wire::kTopicEvent, wire::SchemaId::kEvent, e.t_ns, bytes);
  }
}

void IngestRouter::Malformed(const std::string& why, int64_t t_ns) {
  ++summary_.malformed;
  if (malformed_log_.Allow(t_ns)) BE_LOG_WARN("dropped a malformed message ({}); {} dropped so far", why, summary_.malformed);
}

void IngestRouter::Refuse(const std::string& reason, const std::string& detail, const Sender& sender, int64_t t_ns) {
  const uint64_t n = ++summary_.refused[reason];
  if (refused_log_.Allow(t_ns)) {
    BE_LOG_WARN("refused a message from {} ({}: {}); {} refused for {} so far",
                sender.identity.empty() ? std::string("an unkeyed sender") : sender.identity, reason, detail, n, reason);
  }
}

void IngestRouter::HandleMalformed(const std::string& why, int64_t receipt_ns) {
  ++summary_.messages;
  ++summary_.bad_parts;
  Malformed(why, receipt_ns);
}

std::optional<Refusal> IngestRouter::AdmitZone(const std::string& node_id) const {
  const size_t max = static_cast<size_t>(options_.limits.max_zones);
  if (aggregator_.HasZone(node_id) || node_statuses_.count(node_id) || aggregator_.zone_count() < max) return std::nullopt;
  return Refusal{"too_many_zones", "node " + node_id + ": " + std::to_string(max) + " zones known already (--max-zones)"};
}

void IngestRouter::Handle(const std::string& topic, const std::string& bytes, int64_t t, const Sender& sender) {
  ++summary_.messages;
  std::string why;
  if (topic == wire::kTopicFrame) {
    const auto f = wire::DecodeZoneFrame(bytes, &why);
    if (!f) return Malformed(why, t);
    if (const auto r = CheckAccess(sender, "frame", f->node_id)) return Refuse(r->reason, r->detail, sender, t);
    auto refusal = CheckFrame(*f, options_.limits);
    if (!refusal) refusal = AdmitZone(f->node_id);
    const int64_t t_capture = aggregator_.ToAggregatorTime(f->node_id, f->t_capture_ns);
    if (!refusal) refusal = CheckCaptureTime(t_capture, t, options_.limits);
    // Each detection's own instant too (CheckFrame bounded it to 1.5 s after the frame's): none
    // may lie past receipt + the window, where it would make real frames "late".
    for (const auto& d : f->detections) {
      if (refusal) break;
      if (d.t_capture_ns != 0) refusal = CheckCaptureTime(aggregator_.ToAggregatorTime(f->node_id, d.t_capture_ns), t, options_.limits);
    }
    if (refusal) return Refuse(refusal->reason, refusal->detail, sender, t);
    ++summary_.frames;
    Record(wire::kTopicFrame, wire::SchemaId::kZoneFrame, t, bytes);
    const AggregatorStats before = aggregator_.stats();
    EmitEvents(aggregator_.Feed(*f, t));
    if (aggregator_.stats().outside_view > before.outside_view) {
      Refuse("outside_view", fmt::format("node {}: {} detection(s) outside the zone's view", f->node_id,
                                         aggregator_.stats().outside_view - before.outside_view), sender, t);
    }
    if (aggregator_.stats().zone_conflict > before.zone_conflict) {
      Refuse("zone_conflict", fmt::format("node {}: {} detection(s) away from where the robot's primary zone sees it", f->node_id,
                                          aggregator_.stats().zone_conflict - before.zone_conflict), sender, t);
    }
    // Low latency: the tracks this frame touched, right away, at a stated instant (aggregator
    // clock) that includes every detection of the frame: its latest detection instant (each
    // detection's own t_capture_ns, rolling shutter and exposure, else the frame's time), so
    // that no robot's own measurement of this frame is left out. Robots by the layout's name of
    // the tag, never the sender's label.
    messages::WorldState touched;
    touched.t_ns = t_capture;
    std::vector<const field::Robot*> named;
    for (const auto& d : f->detections) {
      const field::Robot* robot = layout_.FindRobot(d.tag);
      if (!robot) continue;
      named.push_back(robot);
      if (d.t_capture_ns != 0) touched.t_ns = std::max(touched.t_ns, aggregator_.ToAggregatorTime(f->node_id, d.t_capture_ns));
    }
    std::set<std::string> robots;
    for (const field::Robot* robot : named) {
      messages::Track track;
      if (robots.insert(robot->name).second && aggregator_.TrackAt(robot->name, touched.t_ns, &track)) {
        touched.tracks.push_back(track);
      }
    }
    if (!touched.tracks.empty()) {
      const std::string track_bytes = wire::Encode(touched);
      Publish(wire::kTopicTrack, track_bytes);
      // Logged too: the ground truth at capture instants, which belief evaluation uses.
      Record(wire::kTopicTrack, wire::SchemaId::kWorldState, touched.t_ns, track_bytes);
    }
  } else if (topic == wire::kTopicBelief) {
    auto b = wire::DecodeBelief(bytes, &why);
    if (!b) return Malformed(why, t);
    if (const auto r = CheckAccess(sender, "belief", b->robot)) return Refuse(r->reason, r->detail, sender, t);
    if (const auto refusal = CheckBelief(*b, options_.limits)) return Refuse(refusal->reason, refusal->detail, sender, t);
    ++summary_.beliefs;
    b->t_received_ns = t;
    const std::string stamped = wire::Encode(*b);
    Record(wire::kTopicBelief, wire::SchemaId::kBelief, t, stamped);
    Publish(wire::kTopicBelief, stamped);  // viewers may draw beliefs beside the truth
  } else if (topic == wire::kTopicStatus) {
    const auto s = wire::DecodeNodeStatus(bytes, &why);
    if (!s) return Malformed(why, t);
    if (const auto r = CheckAccess(sender, "status", s->node_id)) return Refuse(r->reason, r->detail, sender, t);
    auto refusal = CheckStatus(*s, options_.limits);
    if (!refusal) refusal = AdmitZone(s->node_id);
    if (!refusal && s->clock_offset_ns != 0) {
      // Guarded on a copy: a new node id is remembered only once admitted.
      const auto known = clock_guards_.find(s->node_id);
      ClockOffsetGuard guard = known != clock_guards_.end() ? known->second : ClockOffsetGuard{};
      refusal = guard.Report(s->clock_offset_ns, t, options_.limits);
      if (refusal) refusal->detail = "node " + s->node_id + ": " + refusal->detail;
      if (known != clock_guards_.end() || !refusal) clock_guards_[s->node_id] = guard;
    }
    if (refusal) return Refuse(refusal->reason, refusal->detail, sender, t);
    ++summary_.statuses;
    node_statuses_[s->node_id] = {*s, t};
    Record(wire::kTopicStatus, wire::SchemaId::kNodeStatus, t, bytes);
    Publish(wire::kTopicStatus, bytes);  // for viewers' node panels
    EmitEvents(aggregator_.FeedStatus(*s, t));
    if (s->clock_offset_ns != 0) {
      aggregator_.SetClockOffset(s->node_id, s->clock_offset_ns);
      if (std::abs(s->clock_offset_ns) * 1e-6 > options_.clock_warn_ms && clock_log_.Allow(t)) {
        BE_LOG_WARN("node {}: clock off by {:.1f} ms (over {} ms); capture times are corrected", s->node_id,
                    s->clock_offset_ns * 1e-6, options_.clock_warn_ms);
      }
    }
  } else {
    ++summary_.unknown_topics;
    Malformed("unknown topic '" + topic.substr(0, 40) + "'", t);
  }
}

std::optional<std::string> IngestRouter::HandlePing(const std::string& bytes, int64_t t2_ns, int64_t t3_ns,
                                                    const Sender& sender) {
  std::string why;
  auto ping = wire::DecodePing(bytes, &why);
  if (!ping) {
    Malformed("clock ping: " + why, t2_ns);
    return std::nullopt;
  }
  if (const auto r = CheckAccess(sender, "ping", ping->node_id)) {
    Refuse(r->reason, r->detail, sender, t2_ns);
    return std::nullopt;
  }
  ++summary_.pings;
  ping->t2_aggregator_ns = t2_ns;
  ping->t3_aggregator_ns = t3_ns;
  return wire::Encode(*ping);
}

messages::WorldState IngestRouter::Tick(int64_t now) {
  std::vector<messages::Event> events;
  messages::WorldState w = aggregator_.Tick(now, &events);
  // Zones the fusion forgot (--zone-forget) leave the status map and the clock guards too.
  for (auto it = node_statuses_.begin(); it != node_statuses_.end();) {
    if ((now - it->second.receipt_ns) * 1e-9 <= zone_forget_s_ && aggregator_.HasZone(it->first)) {
      ++it;
      continue;
    }
    BE_LOG_INFO("node {}: not heard from for {} s; forgotten", it->first, zone_forget_s_);
    it = node_statuses_.erase(it);
  }
  for (auto it = clock_guards_.begin(); it != clock_guards_.end();) {
    it = aggregator_.HasZone(it->first) ? std::next(it) : clock_guards_.erase(it);
  }
  w.aggregator_version = options_.aggregator_version;
  const std::string bytes = wire::Encode(w);
  Publish(wire::kTopicWorld, bytes);
  ++summary_.world_published;
  Record(wire::kTopicWorld, wire::SchemaId::kWorldState, now, bytes);
  if (sinks_.record) {  // the Foxglove topics exist for the log only: not encoded when nothing records
    for (const auto& t : w.tracks) {
      Record("/robots/" + t.robot + "/pose", wire::SchemaId::kPoseInFrame, now, wire::EncodePoseInFrame(t, now));
      Record("/tf", wire::SchemaId::kFrameTransform, now, wire::EncodeFrameTransform(t, now));
    }
    if (!scene_recorded_ || now >= next_scene_ns_) {
      Record("/map", wire::SchemaId::kSceneUpdate, now, wire::EncodeSceneUpdate(layout_, w));
      next_scene_ns_ = now + static_cast<int64_t>(1e9 / options_.scene_rate_hz);
      scene_recorded_ = true;
    }
  }
  EmitEvents(events);
  return w;
}

IngestSummary IngestRouter::summary() const {
  IngestSummary s = summary_;
  s.core = aggregator_.stats();
  return s;
}

void RecorderSink::operator()(const std::string& topic, wire::SchemaId schema, int64_t log_time_ns, int64_t publish_time_ns,
                              const std::string& bytes) {
  auto it = channels_.find(topic);
  if (it == channels_.end()) {
    const auto s = wire::SchemaFor(schema);
    it = channels_.emplace(topic, recorder_->AddChannel(topic, s.name, s.encoding, s.data)).first;
  }
  recorder_->Write(it->second, log_time_ns, publish_time_ns, bytes);
}

}  // namespace birdseye::aggregator
