#include "aggregator/metrics.h"

#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include <spdlog/fmt/fmt.h>

#include "core/util/version.h"

namespace birdseye::aggregator {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Labels = std::vector<std::pair<std::string, std::string>>;

// HELP text escaping: backslash and line feed (quotes stay as they are).
std::string EscapeHelp(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

// Writes families one after another; a family's samples follow its HELP and TYPE lines.
class Exposition {
 public:
  void Family(std::string_view name, std::string_view type, std::string_view help) {
    name_ = name;
    out_ += fmt::format("# HELP {} {}\n# TYPE {} {}\n", name, EscapeHelp(help), name, type);
  }
  void Sample(const Labels& labels, double value) { Line(labels, FormatMetricValue(value)); }
  void Count(const Labels& labels, uint64_t value) { Line(labels, std::to_string(value)); }
  // A family of one unlabelled counter.
  void Counter(std::string_view name, std::string_view help, uint64_t value) {
    Family(name, "counter", help);
    Count({}, value);
  }
  std::string Take() { return std::move(out_); }

 private:
  void Line(const Labels& labels, const std::string& value) {
    out_ += name_;
    if (!labels.empty()) {
      out_ += '{';
      for (size_t i = 0; i < labels.size(); ++i) {
        out_ += fmt::format("{}{}=\"{}\"", i ? "," : "", labels[i].first, EscapeLabelValue(labels[i].second));
      }
      out_ += '}';
    }
    out_ += ' ';
    out_ += value;
    out_ += '\n';
  }
  std::string name_, out_;
};

// What one node shows: its zone health from the world (may be missing before the first tick)
// and its latest status (missing until one arrives).
struct NodeView {
  const messages::ZoneHealth* zone = nullptr;
  const NodeStatusReceived* status = nullptr;
};

double AgeSeconds(int64_t now_ns, int64_t then_ns) { return then_ns == 0 ? kNaN : (now_ns - then_ns) / 1e9; }

}  // namespace

std::string EscapeLabelValue(std::string_view value) {
  std::string out;
  for (const char c : value) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string FormatMetricValue(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  return fmt::format("{}", value);
}

std::string RenderMetrics(const MetricsState& s) {
  Exposition e;
  e.Family("birdseye_build_info", "gauge", "Always 1; the aggregator's version as a label.");
  e.Sample({{"version", s.version}}, 1);
  e.Family("birdseye_start_time_seconds", "gauge", "When the aggregator started, Unix time, s.");
  e.Sample({}, s.start_ns / 1e9);
  e.Family("birdseye_uptime_seconds", "gauge", "Time since the aggregator started, s.");
  e.Sample({}, (s.now_ns - s.start_ns) / 1e9);

  // Messages and the fusion's counters.
  const IngestSummary& in = s.ingest;
  e.Family("birdseye_messages_received_total", "counter", "Messages taken, by topic (clock pings on topic clock).");
  e.Count({{"topic", "birdseye/belief"}}, in.beliefs);
  e.Count({{"topic", "birdseye/frame"}}, in.frames);
  e.Count({{"topic", "birdseye/status"}}, in.statuses);
  e.Count({{"topic", "clock"}}, in.pings);
  e.Family("birdseye_malformed_messages_total", "counter",
           "Messages dropped unread: not two ZeroMQ parts (bad_parts), on a topic the aggregator does not take "
           "(unknown_topic), or not decodable (undecodable; clock pings included).");
  e.Count({{"reason", "bad_parts"}}, in.bad_parts);
  e.Count({{"reason", "undecodable"}}, in.malformed - in.unknown_topics - in.bad_parts);
  e.Count({{"reason", "unknown_topic"}}, in.unknown_topics);
  if (!in.refused.empty()) {  // a family needs samples; it appears with the first refusal
    e.Family("birdseye_refused_messages_total", "counter",
             "Well-formed messages refused (not fused, recorded or published), by reason.");
    for (const auto& [reason, n] : in.refused) e.Count({{"reason", reason}}, n);
  }
  e.Counter("birdseye_auth_denied_total", "CURVE handshakes denied: keys not under --authorized (0 with keys off).", s.auth_denied);
  e.Counter("birdseye_messages_published_total", "Messages sent to subscribers.", in.published);
  e.Counter("birdseye_world_states_total", "World states published (ticks).", in.world_published);
  e.Counter("birdseye_detections_total", "Detections fed to the fusion.", in.core.detections);
  e.Counter("birdseye_detections_applied_total", "Detections used as measurements (down-weighted included).", in.core.applied);
  e.Counter("birdseye_detections_down_weighted_total", "Detections past the gate, used with less weight.", in.core.down_weighted);
  e.Family("birdseye_detections_dropped_total", "counter",
           "Detections not used: outliers (rejected), older than the reorder window (too_late), tags of no robot "
           "(unknown_robot).");
  e.Count({{"reason", "rejected"}}, in.core.rejected);
  e.Count({{"reason", "too_late"}}, in.core.too_late);
  e.Count({{"reason", "unknown_robot"}}, in.core.unknown_robot);
  e.Counter("birdseye_handovers_total", "Times a robot's primary zone changed.", in.core.handovers);
  e.Counter("birdseye_field_events_total", "Region, line and contact events.", in.core.field_events);

  // Nodes: every node the world lists or a status came from.
  std::map<std::string, NodeView> nodes;
  for (const auto& z : s.world.zones) nodes[z.node_id].zone = &z;
  for (const auto& [id, st] : s.node_statuses) nodes[id].status = &st;
  auto per_node = [&](std::string_view name, std::string_view type, std::string_view help, auto value) {
    e.Family(name, type, help);
    for (const auto& [id, v] : nodes) e.Sample({{"node", id}}, value(v));
  };
  // A counter per node; 0 where the node's source of it has not arrived yet.
  auto per_node_count = [&](std::string_view name, std::string_view help, auto value) {
    e.Family(name, "counter", help);
    for (const auto& [id, v] : nodes) e.Count({{"node", id}}, value(v));
  };
  auto from_zone = [](auto field) {
    return [field](const NodeView& v) { return v.zone ? static_cast<double>(field(*v.zone)) : kNaN; };
  };
  auto from_status = [](auto field) {
    return [field](const NodeView& v) { return v.status ? static_cast<double>(field(v.status->status)) : kNaN; };
  };
  using Z = messages::ZoneHealth;
  using N = messages::NodeStatus;
  per_node("birdseye_node_up", "gauge", "1 while the node's frames arrive, 0 when its zone is stale.",
           from_zone([](const Z& z) { return z.stale ? 0 : 1; }));
  per_node("birdseye_node_frames_per_second", "gauge", "Frames per second received from the node (aggregator's count).",
           from_zone([](const Z& z) { return z.fps; }));
  per_node_count("birdseye_node_frames_received_total", "Frames received from the node.",
                 [](const NodeView& v) { return v.zone ? v.zone->frames : 0; });
  per_node("birdseye_node_last_frame_age_seconds", "gauge", "Time since the node's latest frame arrived, s.",
           [&](const NodeView& v) { return v.zone ? AgeSeconds(s.now_ns, v.zone->last_frame_ns) : kNaN; });
  per_node("birdseye_node_last_status_age_seconds", "gauge", "Time since the node's latest status arrived, s.",
           [&](const NodeView& v) { return v.status ? AgeSeconds(s.now_ns, v.status->receipt_ns) : kNaN; });
  per_node("birdseye_node_capture_to_aggregator_seconds", "gauge",
           "Mean time from capture (node clock, offset corrected) to receipt at the aggregator, s.",
           from_zone([](const Z& z) { return z.capture_to_aggregator_ms / 1e3; }));
  per_node("birdseye_node_transport_seconds", "gauge", "Mean time from the node's send to receipt, s.",
           from_zone([](const Z& z) { return z.transport_ms / 1e3; }));
  per_node("birdseye_node_clock_offset_seconds", "gauge", "The node's clock offset, aggregator minus node, s.",
           from_zone([](const Z& z) { return z.clock_offset_ns / 1e9; }));
  per_node("birdseye_node_camera_frames_per_second", "gauge", "Frames per second the node reports processing.",
           from_status([](const N& n) { return n.fps; }));
  per_node("birdseye_node_detect_seconds", "gauge", "The node's tag detection time per frame, s.",
           from_status([](const N& n) { return n.detect_ms / 1e3; }));
  per_node("birdseye_node_map_seconds", "gauge", "The node's mapping time per frame, s.",
           from_status([](const N& n) { return n.map_ms / 1e3; }));
  per_node("birdseye_node_capture_to_result_seconds", "gauge", "The node's capture to result time, s.",
           from_status([](const N& n) { return n.capture_to_result_ms / 1e3; }));
  per_node_count("birdseye_node_frames_processed_total", "Frames the node reports processing since it started.",
                 [](const NodeView& v) { return v.status ? v.status->status.frames : 0; });
  per_node_count("birdseye_node_source_reopens_total", "Times the node reopened its camera after it failed or went silent.",
                 [](const NodeView& v) { return v.status ? v.status->status.source_reopens : 0; });
  per_node_count("birdseye_node_dropped_frames_total", "Camera frames the node reports dropping since it started.",
                 [](const NodeView& v) { return v.status ? v.status->status.dropped_frames : 0; });
  per_node_count("birdseye_node_dropped_messages_total", "Messages the node reports dropping since it started.",
                 [](const NodeView& v) { return v.status ? v.status->status.dropped_messages : 0; });
  per_node("birdseye_node_cpu_temperature_celsius", "gauge", "The node's CPU temperature, degrees Celsius.",
           from_status([](const N& n) { return n.cpu_temperature_c; }));
  per_node("birdseye_node_load1", "gauge", "The node's 1-minute load average.", from_status([](const N& n) { return n.load_1m; }));
  per_node("birdseye_node_clock_rtt_seconds", "gauge", "Round trip of the node's latest clock ping, s.",
           from_status([](const N& n) { return n.clock_rtt_ms / 1e3; }));
  per_node("birdseye_node_calibration_residual_pixels", "gauge", "The node's calibration reprojection residual, px.",
           from_status([](const N& n) { return n.calibration_residual_px; }));
  e.Family("birdseye_node_calibration_info", "gauge", "Always 1; the node's calibration id as a label.");
  for (const auto& [id, v] : nodes) {
    const std::string calibration = v.status ? v.status->status.calibration_id : v.zone ? v.zone->calibration_id : "";
    e.Sample({{"node", id}, {"calibration", calibration}}, 1);
  }
  e.Family("birdseye_node_camera_state", "gauge", "1 for the camera state the node reports, 0 for the others.");
  for (const auto& [id, v] : nodes) {
    const auto current = v.status ? v.status->status.camera_state : messages::CameraState::kUnknown;
    for (const auto c : {messages::CameraState::kEnded, messages::CameraState::kNoFrames, messages::CameraState::kOk,
                         messages::CameraState::kReopening, messages::CameraState::kUnknown}) {
      e.Sample({{"node", id}, {"state", messages::ToString(c)}}, c == current ? 1 : 0);
    }
  }

  // Robots: the layout's and any other track.
  std::map<std::string, const messages::Track*> robots;
  for (const auto& r : s.robots) robots[r] = nullptr;
  for (const auto& t : s.world.tracks) robots[t.robot] = &t;
  e.Family("birdseye_robot_state", "gauge", "1 for the robot's track state, 0 for the others (all 0: no track).");
  for (const auto& [robot, t] : robots) {
    for (const auto state : {messages::TrackState::kCoasting, messages::TrackState::kConfirmed, messages::TrackState::kLost,
                             messages::TrackState::kTentative}) {
      e.Sample({{"robot", robot}, {"state", messages::ToString(state)}}, t && t->state == state ? 1 : 0);
    }
  }
  e.Family("birdseye_robot_last_seen_age_seconds", "gauge", "Time since the robot's latest measurement (capture time), s.");
  for (const auto& [robot, t] : robots) e.Sample({{"robot", robot}}, t ? AgeSeconds(s.now_ns, t->last_seen_ns) : kNaN);
  e.Family("birdseye_robot_zones", "gauge", "Zones that see the robot now.");
  for (const auto& [robot, t] : robots) e.Sample({{"robot", robot}}, t ? static_cast<double>(t->zones.size()) : 0);

  if (s.recording.enabled) {
    e.Counter("birdseye_recording_bytes_total", "Bytes written to MCAP segments, B.", s.recording.bytes);
    e.Counter("birdseye_recording_segments_total", "MCAP segments opened.", s.recording.segments);
    e.Counter("birdseye_recording_messages_total", "Messages written to MCAP segments.", s.recording.messages);
    e.Counter("birdseye_recording_write_errors_total", "Failed writes, fsyncs and segment opens of the recording (a full disk).",
              s.recording.write_errors);
    e.Counter("birdseye_recording_dropped_messages_total",
              "Messages lost to a write outage: the --record-buffer full, or still held at exit.", s.recording.dropped_messages);
    e.Family("birdseye_recording_outage_seconds_total", "counter", "Time not recording because writes failed, s.");
    e.Sample({}, s.recording.outage_seconds);
    e.Family("birdseye_recording_paused", "gauge", "1 while writes fail and messages wait in the buffer, else 0.");
    e.Sample({}, s.recording.paused ? 1 : 0);
    e.Family("birdseye_recording_buffered_bytes", "gauge", "Bytes of messages waiting for the recording to resume, B.");
    e.Sample({}, static_cast<double>(s.recording.buffered_bytes));
  }
  return e.Take();
}

void SetFaults(const record::RecorderFaults& f, RecordingCounters* c) {
  c->write_errors = f.write_errors;
  c->dropped_messages = f.dropped_messages;
  c->outage_seconds = f.outage_seconds;
  c->paused = f.in_outage;
  c->buffered_bytes = f.buffered_bytes;
}

std::string RecordingStatus(const record::RecorderFaults& f) {
  if (f.in_outage) {
    return fmt::format(", recording paused {:.0f} s ({} held, {} dropped, {} write errors)", f.outage_seconds,
                       f.buffered_messages, f.dropped_messages, f.write_errors);
  }
  if (f.write_errors == 0 && f.dropped_messages == 0) return "";
  return fmt::format(", recording: {} write errors, {} dropped, {:.0f} s paused", f.write_errors, f.dropped_messages,
                     f.outage_seconds);
}

std::string MetricsBuildVersion() {
  const std::string git = util::GitDescribe();
  return util::ProjectVersion() + (git.empty() ? "" : " (git " + git + ")");
}

MetricsState MetricsStateOf(const IngestRouter& router, messages::WorldState world, const field::FieldLayout& layout,
                            const RecordingCounters& recording, int64_t start_ns, int64_t now_ns) {
  MetricsState s;
  s.version = MetricsBuildVersion();
  s.start_ns = start_ns;
  s.now_ns = now_ns;
  s.ingest = router.summary();
  s.world = std::move(world);
  s.node_statuses = router.node_statuses();
  for (const auto& r : layout.robots) s.robots.push_back(r.name);
  s.recording = recording;
  return s;
}

void MetricsBoard::Publish(MetricsState state) {
  std::lock_guard lock(mutex_);
  state_ = std::move(state);
}

MetricsState MetricsBoard::Latest() const {
  std::lock_guard lock(mutex_);
  return state_;
}

}  // namespace birdseye::aggregator
