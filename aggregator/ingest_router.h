#pragma once
// The aggregator's ingest router, free of sockets: every message the aggregator receives goes
// through Handle() (zone frames, node statuses, robots' beliefs; anything else is counted as
// malformed), every clock ping through HandlePing(), and the fixed-rate tick through Tick().
// The router fuses (aggregator/aggregator.h), records and republishes through two sinks, so the
// live process (aggregator/app.cc) wires them to its Recorder and PUB socket, and tests and
// `birdseye-log refuse` (logtool/refuse.h) wire them to vectors or a Recorder and drive the
// same code with recorded times. The clock is injected: every call takes the aggregator time
// it happens at; nothing here reads a clock.
//
// Topics and schemas (as recorded; log time = publish time unless said otherwise):
//   birdseye/frame   ZoneFrame      at receipt (then fused)
//   birdseye/track   WorldState     the tracks a frame touched, at the frame's capture time on the
//                                   aggregator clock (also published)
//   birdseye/status  NodeStatus     at receipt (also published; clock offset applied to the node)
//   birdseye/belief  Belief         at receipt, t_received stamped (also published)
//   birdseye/world   WorldState     per Tick (also published)
//   /robots/R/pose   PoseInFrame    per Tick and track
//   /tf              FrameTransform per Tick and track
//   /map             SceneUpdate    on a Tick, at most scene_rate_hz
//   birdseye/event   Event          at the event's time (also published)
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "aggregator/aggregator.h"
#include "aggregator/limits.h"
#include "core/field/field_layout.h"
#include "core/messages/messages.h"
#include "core/util/rate_limiter.h"
#include "core/wire/schemas.h"

namespace birdseye::record {
class Recorder;
}

namespace birdseye::aggregator {

// Where the router's output goes; an empty function drops that output.
struct IngestSinks {
  // Logs one message: topic, its schema (wire::SchemaFor), log and publish time (aggregator
  // clock, ns), serialized bytes.
  std::function<void(const std::string& topic, wire::SchemaId schema, int64_t log_time_ns, int64_t publish_time_ns,
                     const std::string& bytes)>
      record;
  // Sends one message to subscribers: topic (the first ZeroMQ frame), serialized bytes.
  std::function<void(const std::string& topic, const std::string& bytes)> publish;
};

struct IngestRouterOptions {
  double scene_rate_hz = 5;  // foxglove.SceneUpdate (/map) rate in the log, Hz
  double clock_warn_ms = 5;  // warn when a node's clock is further off than this, ms
  std::string aggregator_version;  // stamped on every published WorldState (util::VersionLine), "" none
  IngestLimits limits;  // what a message may carry and when (aggregator/limits.h); past it, refused
  // True when in range; otherwise false with *why naming --scene-rate, --clock-warn or the limit's flag.
  bool Check(std::string* why = nullptr) const;
};

// Who sent a message, as the transport authenticated it.
struct Sender {
  // The CURVE identity the aggregator's ZAP handler gave the sender's key: "nodes/<node_id>",
  // "robots/<robot>" or "viewers/<name>" (the key file's place under --authorized). "" when keys
  // are off: anyone, every message admitted as before.
  std::string identity;
};

// Counters since construction.
struct IngestSummary {
  uint64_t messages = 0;         // messages handled (Handle and HandleMalformed; pings apart)
  uint64_t malformed = 0;        // of those and of pings: undecodable, wrong shape or unknown topic
  uint64_t unknown_topics = 0;   // of malformed: on a topic the router does not take
  uint64_t bad_parts = 0;        // of malformed: not taken apart (HandleMalformed)
  uint64_t frames = 0;           // zone frames fused
  uint64_t statuses = 0;         // node statuses taken
  uint64_t beliefs = 0;          // beliefs stamped, recorded and republished
  uint64_t pings = 0;            // clock pings answered
  uint64_t world_published = 0;  // world states (ticks)
  uint64_t recorded = 0;         // messages handed to sinks.record
  uint64_t published = 0;        // messages handed to sinks.publish
  // Well-formed messages refused (not fused, recorded or published; outside_view and
  // zone_conflict apart: their frames are recorded, only the offending detections go unfused), by reason: a short
  // snake_case word such as "identity_mismatch" or "capture_time" (see Refuse). Exposed as
  // birdseye_refused_messages_total{reason=...}.
  std::map<std::string, uint64_t> refused;
  AggregatorStats core;          // the fusion's own counters
};

// All refusals of s, whatever the reason.
uint64_t RefusedTotal(const IngestSummary& s);

// A node's latest status and when it arrived.
struct NodeStatusReceived {
  messages::NodeStatus status;
  int64_t receipt_ns = 0;  // aggregator clock
};

// Not thread-safe; not copyable (the sinks usually refer to their owner's state).
class IngestRouter {
 public:
  // Aborts when options fail Check (entry points check them first). layout and options are
  // copied.
  IngestRouter(const field::FieldLayout& layout, const AggregatorOptions& options, const IngestRouterOptions& router_options,
               IngestSinks sinks);
  IngestRouter(const IngestRouter&) = delete;
  IngestRouter& operator=(const IngestRouter&) = delete;

  // One received message (topic, serialized body) at receipt_ns (aggregator clock). Never
  // throws: malformed bodies and unknown topics are counted, logged at a limited rate, and
  // neither recorded nor published.
  // sender is who sent it (default: keys off, anyone).
  void Handle(const std::string& topic, const std::string& bytes, int64_t receipt_ns, const Sender& sender = {});
  // A received message that could not be taken apart (e.g. the wrong number of ZeroMQ parts):
  // counted and logged at a limited rate with why.
  void HandleMalformed(const std::string& why, int64_t receipt_ns);
  // A clock ping received at t2_ns and answered at t3_ns (aggregator clock): the reply's bytes,
  // or nullopt (counted as malformed) when the ping does not decode, or (refused) when sender
  // may not ping for its node id (aggregator/access.h).
  std::optional<std::string> HandlePing(const std::string& bytes, int64_t t2_ns, int64_t t3_ns, const Sender& sender = {});
  // The fixed-rate tick at now_ns: publishes and records the world state, records each track's
  // /robots/NAME/pose and /tf, the /map scene when due, and the tick's events. Returns the world
  // state.
  messages::WorldState Tick(int64_t now_ns);

  // Publishes and records events raised outside the fusion (the site folder's config_refused).
  void EmitEvents(const std::vector<messages::Event>& events);

  IngestSummary summary() const;
  const Aggregator& aggregator() const { return aggregator_; }
  // Each node's latest decoded status, by node id (for the metrics); nodes not heard from for
  // --zone-forget are dropped at the next Tick.
  const std::map<std::string, NodeStatusReceived>& node_statuses() const { return node_statuses_; }

 private:
  void Record(const std::string& topic, wire::SchemaId schema, int64_t t_ns, const std::string& bytes);
  void Publish(const std::string& topic, const std::string& bytes);
  void Malformed(const std::string& why, int64_t t_ns);
  // "too_many_zones" when node_id is new and --max-zones zones are known; nullopt otherwise.
  std::optional<Refusal> AdmitZone(const std::string& node_id) const;
  // Counts a well-formed message refused for reason (summary().refused) and logs it at a limited
  // rate with detail and the sender's identity. The reasons (access rules in aggregator/access.h,
  // limits in aggregator/limits.h):
  //   role               (keys on) the sender's role may not send this (aggregator/access.h)
  //   identity_mismatch  (keys on) a node or robot key sending for another node id or robot
  //   revoked            (keys on) the sender's key left --authorized after it connected
  //   bad_name             a node id or robot name empty, over --max-name-length or not of [A-Za-z0-9_.-]
  //   too_long             another text field (status texts, belief labels) over --max-text-length
  //   too_many_detections  a frame with more than --max-detections detections
  //   too_many_tags        a frame with more than --max-known-tags known_tags
  //   too_many_objects     a belief with more than --max-objects objects
  //   bad_value            a detection not finite, beyond 1e6 m, or with a covariance not symmetric non-negative
  //   too_many_zones       a frame or status of a new node id while --max-zones are known
  //   capture_time         a frame captured (on the aggregator clock) outside receipt +- --capture-window
  //                        (or a detection's own instant outside its frame's readout and exposure, 0..2 s)
  //   clock_offset         a status whose clock offset is beyond --max-clock-offset or jumps past
  //                        --max-clock-jump (the whole status refused, the previous offset kept)
  //   outside_view         a frame (recorded) with a detection outside its zone's view, not fused (Aggregator::Feed)
  //   zone_conflict        a frame (recorded) with a detection far from where the robot's primary zone sees it, not fused
  // The last two are counted once per frame, which is still recorded (its other detections fused).
  void Refuse(const std::string& reason, const std::string& detail, const Sender& sender, int64_t t_ns);

  field::FieldLayout layout_;
  IngestRouterOptions options_;
  IngestSinks sinks_;
  Aggregator aggregator_;
  IngestSummary summary_;
  std::map<std::string, NodeStatusReceived> node_statuses_;
  std::map<std::string, ClockOffsetGuard> clock_guards_;  // by node id, kept while the zone is known
  double zone_forget_s_ = 60;  // AggregatorOptions::zone_forget_s: node statuses older are dropped
  int64_t next_scene_ns_ = 0;
  bool scene_recorded_ = false;
  util::RateLimiter malformed_log_, refused_log_, clock_log_{5'000'000'000};
};

// A record sink onto a Recorder: one channel per topic, declared on first use with the schema
// of wire::SchemaFor. The recorder is not owned and must outlive the sink; not copyable (a copy
// would declare the channels again), so IngestSinks::record refers to it:
// `sinks.record = [&sink](const auto&... a) { sink(a...); };`
class RecorderSink {
 public:
  explicit RecorderSink(record::Recorder* recorder) : recorder_(recorder) {}
  RecorderSink(const RecorderSink&) = delete;
  RecorderSink& operator=(const RecorderSink&) = delete;
  void operator()(const std::string& topic, wire::SchemaId schema, int64_t log_time_ns, int64_t publish_time_ns,
                  const std::string& bytes);

 private:
  record::Recorder* recorder_;
  std::map<std::string, int> channels_;  // topic -> recorder channel
};

}  // namespace birdseye::aggregator
