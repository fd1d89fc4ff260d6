#include "core/wire/wire.h"

#include <cmath>

#include "proto/birdseye.pb.h"

namespace birdseye::wire {
namespace {

namespace pb = ::birdseye::v1;

template <typename P>
std::optional<P> Parse(const std::string& bytes, std::string* why) {
  P p;
  if (!p.ParseFromString(bytes)) {
    if (why) *why = "malformed protobuf (" + std::to_string(bytes.size()) + " bytes)";
    return std::nullopt;
  }
  if (p.schema_version() != kSchemaVersion) {
    if (why) *why = "schema version " + std::to_string(p.schema_version()) + ", expected " + std::to_string(kSchemaVersion);
    return std::nullopt;
  }
  return p;
}

void PutCov(const Eigen::Matrix2d& c, google::protobuf::RepeatedField<double>* out) {
  out->Add(c(0, 0));
  out->Add(c(0, 1));
  out->Add(c(1, 0));
  out->Add(c(1, 1));
}

bool GetCov(const google::protobuf::RepeatedField<double>& in, Eigen::Matrix2d* c) {
  if (in.size() == 0) {
    c->setZero();
    return true;
  }
  if (in.size() != 4) return false;
  *c << in[0], in[1], in[2], in[3];
  return true;
}

pb::TrackState ToProto(messages::TrackState s) {
  switch (s) {
    case messages::TrackState::kTentative: return pb::TRACK_STATE_TENTATIVE;
    case messages::TrackState::kConfirmed: return pb::TRACK_STATE_CONFIRMED;
    case messages::TrackState::kCoasting: return pb::TRACK_STATE_COASTING;
    case messages::TrackState::kLost: return pb::TRACK_STATE_LOST;
  }
  return pb::TRACK_STATE_UNSPECIFIED;
}

messages::TrackState FromProto(pb::TrackState s) {
  switch (s) {
    case pb::TRACK_STATE_CONFIRMED: return messages::TrackState::kConfirmed;
    case pb::TRACK_STATE_COASTING: return messages::TrackState::kCoasting;
    case pb::TRACK_STATE_LOST: return messages::TrackState::kLost;
    default: return messages::TrackState::kTentative;
  }
}

}  // namespace

std::string Encode(const messages::ZoneFrame& m) {
  pb::ZoneFrame p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_node_id(m.node_id);
  p.set_seq(m.seq);
  p.set_t_capture_ns(m.t_capture_ns);
  p.set_t_sent_ns(m.t_sent_ns);
  p.set_image_width(m.image_width);
  p.set_image_height(m.image_height);
  p.set_detect_ms(m.detect_ms);
  p.set_map_ms(m.map_ms);
  for (int t : m.known_tags) p.add_known_tags(t);
  for (const auto& d : m.detections) {
    auto* q = p.add_detections();
    q->set_tag_id(d.tag);
    q->set_robot(d.robot);
    for (const auto& c : d.corners_px) {
      q->add_corners_px(c.x());
      q->add_corners_px(c.y());
    }
    q->set_decision_margin(d.decision_margin);
    q->set_hamming(d.hamming);
    q->set_x(d.x);
    q->set_y(d.y);
    q->set_yaw(d.yaw);
    PutCov(d.cov_xy, q->mutable_cov_xy());
    q->set_yaw_var(d.yaw_var);
    q->set_tag_height(d.tag_height);
    q->set_t_capture_ns(d.t_capture_ns);
  }
  return p.SerializeAsString();
}

std::optional<messages::ZoneFrame> DecodeZoneFrame(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::ZoneFrame>(bytes, why);
  if (!p) return std::nullopt;
  if (p->node_id().empty()) {
    if (why) *why = "zone frame without node_id";
    return std::nullopt;
  }
  messages::ZoneFrame m;
  m.node_id = p->node_id();
  m.seq = p->seq();
  m.t_capture_ns = p->t_capture_ns();
  m.t_sent_ns = p->t_sent_ns();
  m.image_width = p->image_width();
  m.image_height = p->image_height();
  m.detect_ms = p->detect_ms();
  m.map_ms = p->map_ms();
  m.known_tags.assign(p->known_tags().begin(), p->known_tags().end());
  for (const auto& q : p->detections()) {
    messages::Detection d;
    d.tag = q.tag_id();
    d.robot = q.robot();
    if (q.corners_px_size() != 0 && q.corners_px_size() != 8) {
      if (why) *why = "detection of tag " + std::to_string(q.tag_id()) + " has " + std::to_string(q.corners_px_size()) + " corner numbers, expected 8";
      return std::nullopt;
    }
    for (int k = 0; k < q.corners_px_size() / 2; ++k) d.corners_px[k] = Eigen::Vector2d(q.corners_px(2 * k), q.corners_px(2 * k + 1));
    d.decision_margin = q.decision_margin();
    d.hamming = q.hamming();
    d.x = q.x();
    d.y = q.y();
    d.yaw = q.yaw();
    if (!GetCov(q.cov_xy(), &d.cov_xy)) {
      if (why) *why = "detection of tag " + std::to_string(q.tag_id()) + ": cov_xy needs 4 numbers";
      return std::nullopt;
    }
    d.yaw_var = q.yaw_var();
    d.tag_height = q.tag_height();
    d.t_capture_ns = q.t_capture_ns();
    if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.yaw)) {
      if (why) *why = "detection of tag " + std::to_string(q.tag_id()) + " has a non-finite pose";
      return std::nullopt;
    }
    m.detections.push_back(d);
  }
  return m;
}

std::string Encode(const messages::NodeStatus& m) {
  pb::NodeStatus p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_node_id(m.node_id);
  p.set_t_sent_ns(m.t_sent_ns);
  p.set_fps(m.fps);
  p.set_capture_to_result_ms(m.capture_to_result_ms);
  p.set_detect_ms(m.detect_ms);
  p.set_map_ms(m.map_ms);
  p.set_frames(m.frames);
  p.set_dropped_frames(m.dropped_frames);
  p.set_dropped_messages(m.dropped_messages);
  p.set_cpu_temperature_c(m.cpu_temperature_c);
  p.set_load_1m(m.load_1m);
  p.set_camera_state(static_cast<pb::CameraState>(static_cast<int>(m.camera_state)));
  p.set_calibration_id(m.calibration_id);
  p.set_calibration_residual_px(m.calibration_residual_px);
  p.set_clock_offset_ns(m.clock_offset_ns);
  p.set_clock_rtt_ms(m.clock_rtt_ms);
  p.set_source_reopens(m.source_reopens);
  p.set_source_error(m.source_error);
  p.set_version(m.version);
  p.set_config_source(m.config_source);
  p.set_config_error(m.config_error);
  p.set_site_revision(m.site_revision);
  p.set_drift_mm(m.drift_mm);
  p.set_drift_floor_mm(m.drift_floor_mm);
  p.set_drift_px(m.drift_px);
  p.set_drift_tags(m.drift_tags);
  p.set_reregistrations(m.reregistrations);
  p.set_uptime_s(m.uptime_s);
  p.set_serve_endpoint(m.serve_endpoint);
  p.set_bad_frames(m.bad_frames);
  p.set_floor_sigma_mm(m.floor_sigma_mm);
  p.set_floor_sigma_worst_mm(m.floor_sigma_worst_mm);
  return p.SerializeAsString();
}

std::optional<messages::NodeStatus> DecodeNodeStatus(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::NodeStatus>(bytes, why);
  if (!p) return std::nullopt;
  messages::NodeStatus m;
  m.node_id = p->node_id();
  m.t_sent_ns = p->t_sent_ns();
  m.fps = p->fps();
  m.capture_to_result_ms = p->capture_to_result_ms();
  m.detect_ms = p->detect_ms();
  m.map_ms = p->map_ms();
  m.frames = p->frames();
  m.dropped_frames = p->dropped_frames();
  m.dropped_messages = p->dropped_messages();
  m.cpu_temperature_c = p->cpu_temperature_c();
  m.load_1m = p->load_1m();
  const int state = p->camera_state();
  m.camera_state = state >= 0 && state <= 4 ? static_cast<messages::CameraState>(state) : messages::CameraState::kUnknown;
  m.calibration_id = p->calibration_id();
  m.calibration_residual_px = p->calibration_residual_px();
  m.clock_offset_ns = p->clock_offset_ns();
  m.clock_rtt_ms = p->clock_rtt_ms();
  m.source_reopens = p->source_reopens();
  m.source_error = p->source_error();
  m.version = p->version();
  m.config_source = p->config_source();
  m.config_error = p->config_error();
  m.site_revision = p->site_revision();
  m.drift_mm = p->drift_mm();
  m.drift_floor_mm = p->drift_floor_mm();
  m.drift_px = p->drift_px();
  m.drift_tags = p->drift_tags();
  m.reregistrations = p->reregistrations();
  m.uptime_s = p->uptime_s();
  m.serve_endpoint = p->serve_endpoint();
  m.bad_frames = p->bad_frames();
  m.floor_sigma_mm = p->floor_sigma_mm();
  m.floor_sigma_worst_mm = p->floor_sigma_worst_mm();
  return m;
}

std::string Encode(const messages::WorldState& m) {
  pb::WorldState p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_t_ns(m.t_ns);
  p.set_seq(m.seq);
  for (const auto& t : m.tracks) {
    auto* q = p.add_tracks();
    q->set_robot(t.robot);
    q->set_tag_id(t.tag);
    q->set_x(t.x);
    q->set_y(t.y);
    q->set_yaw(t.yaw);
    q->set_vx(t.vx);
    q->set_vy(t.vy);
    q->set_yaw_rate(t.yaw_rate);
    PutCov(t.cov_xy, q->mutable_cov_xy());
    q->set_yaw_var(t.yaw_var);
    q->set_state(ToProto(t.state));
    q->set_last_seen_ns(t.last_seen_ns);
    for (const auto& z : t.zones) q->add_zones(z);
  }
  for (const auto& z : m.zones) {
    auto* q = p.add_zones();
    q->set_node_id(z.node_id);
    q->set_stale(z.stale);
    q->set_fps(z.fps);
    q->set_last_frame_ns(z.last_frame_ns);
    q->set_clock_offset_ns(z.clock_offset_ns);
    q->set_calibration_id(z.calibration_id);
    q->set_frames(z.frames);
    q->set_capture_to_aggregator_ms(z.capture_to_aggregator_ms);
    q->set_transport_ms(z.transport_ms);
    q->set_degraded(z.degraded);
    q->set_drift_mm(z.drift_mm);
    q->set_drift_floor_mm(z.drift_floor_mm);
    q->set_drift_px(z.drift_px);
    q->set_config_error(z.config_error);
  }
  p.set_aggregator_version(m.aggregator_version);
  return p.SerializeAsString();
}

std::optional<messages::WorldState> DecodeWorldState(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::WorldState>(bytes, why);
  if (!p) return std::nullopt;
  messages::WorldState m;
  m.t_ns = p->t_ns();
  m.seq = p->seq();
  for (const auto& q : p->tracks()) {
    messages::Track t;
    t.robot = q.robot();
    t.tag = q.tag_id();
    t.x = q.x();
    t.y = q.y();
    t.yaw = q.yaw();
    t.vx = q.vx();
    t.vy = q.vy();
    t.yaw_rate = q.yaw_rate();
    if (!GetCov(q.cov_xy(), &t.cov_xy)) {
      if (why) *why = "track " + q.robot() + ": cov_xy needs 4 numbers";
      return std::nullopt;
    }
    t.yaw_var = q.yaw_var();
    t.state = FromProto(q.state());
    t.last_seen_ns = q.last_seen_ns();
    t.zones.assign(q.zones().begin(), q.zones().end());
    m.tracks.push_back(t);
  }
  for (const auto& q : p->zones()) {
    m.zones.push_back({q.node_id(), q.stale(), q.fps(), q.last_frame_ns(), q.clock_offset_ns(), q.calibration_id(), q.frames(),
                       q.capture_to_aggregator_ms(), q.transport_ms(), q.degraded(), q.drift_mm(), q.drift_floor_mm(),
                       q.drift_px(), q.config_error()});
  }
  m.aggregator_version = p->aggregator_version();
  return m;
}

std::string Encode(const messages::Event& m) {
  pb::Event p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_t_ns(m.t_ns);
  p.set_kind(messages::KindName(m));
  p.set_subject(m.subject);
  p.set_detail(m.detail);
  p.set_other(m.other);
  p.set_value(m.value);
  return p.SerializeAsString();
}

std::optional<messages::Event> DecodeEvent(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::Event>(bytes, why);
  if (!p) return std::nullopt;
  if (p->kind().empty()) {
    if (why) *why = "event without a kind";
    return std::nullopt;
  }
  // A kind of a newer birdseye is kept by its name (kOther), so no recorded event is lost.
  const auto kind = messages::EventKindFromString(p->kind());
  return messages::Event{p->t_ns(),    kind.value_or(messages::EventKind::kOther),
                         p->subject(), p->detail(),
                         p->other(),   p->value(),
                         kind ? std::string() : p->kind()};
}

std::string Encode(const messages::Belief& m) {
  pb::Belief p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_robot(m.robot);
  p.set_t_ns(m.t_ns);
  p.set_t_received_ns(m.t_received_ns);
  p.set_has_pose(m.has_pose);
  p.set_x(m.x);
  p.set_y(m.y);
  p.set_yaw(m.yaw);
  for (const auto& o : m.objects) {
    auto* q = p.add_objects();
    q->set_label(o.label);
    q->set_x(o.x);
    q->set_y(o.y);
  }
  return p.SerializeAsString();
}

std::optional<messages::Belief> DecodeBelief(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::Belief>(bytes, why);
  if (!p) return std::nullopt;
  auto fail = [&](const std::string& s) -> std::optional<messages::Belief> {
    if (why) *why = s;
    return std::nullopt;
  };
  if (p->robot().empty()) return fail("belief without a robot name");
  messages::Belief m;
  m.robot = p->robot();
  m.t_ns = p->t_ns();
  m.t_received_ns = p->t_received_ns();
  m.has_pose = p->has_pose();
  m.x = p->x();
  m.y = p->y();
  m.yaw = p->yaw();
  if (m.has_pose && !(std::isfinite(m.x) && std::isfinite(m.y) && std::isfinite(m.yaw))) {
    return fail("belief of " + m.robot + ": pose is not finite");
  }
  for (const auto& q : p->objects()) {
    if (!(std::isfinite(q.x()) && std::isfinite(q.y()))) return fail("belief of " + m.robot + ": object '" + q.label() + "' is not finite");
    m.objects.push_back({q.label(), q.x(), q.y()});
  }
  return m;
}

std::string Encode(const Ping& m) {
  pb::Ping p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_node_id(m.node_id);
  p.set_id(m.id);
  p.set_t1_node_ns(m.t1_node_ns);
  p.set_t2_aggregator_ns(m.t2_aggregator_ns);
  p.set_t3_aggregator_ns(m.t3_aggregator_ns);
  return p.SerializeAsString();
}

std::optional<Ping> DecodePing(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::Ping>(bytes, why);
  if (!p) return std::nullopt;
  return Ping{p->node_id(), p->id(), p->t1_node_ns(), p->t2_aggregator_ns(), p->t3_aggregator_ns()};
}

namespace {

bool GetOutline(const pb::TagOutline& q, messages::TagOutline* t, std::string* why) {
  if (q.corners_px_size() != 0 && q.corners_px_size() != 8) {
    if (why) *why = "outline of tag " + std::to_string(q.tag_id()) + " has " + std::to_string(q.corners_px_size()) +
                    " corner numbers, expected 8";
    return false;
  }
  for (const double v : q.corners_px()) {
    if (!std::isfinite(v)) {
      if (why) *why = "outline of tag " + std::to_string(q.tag_id()) + " has a non-finite corner";
      return false;
    }
  }
  t->tag = q.tag_id();
  t->corners_px.assign(q.corners_px().begin(), q.corners_px().end());
  t->robot = q.robot();
  return true;
}

}  // namespace

std::string Encode(const messages::CameraRequest& m) {
  pb::CameraRequest p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_what(m.what == messages::CameraRequest::What::kZone ? pb::CameraRequest::WHAT_ZONE : pb::CameraRequest::WHAT_FRAME);
  p.set_after_seq(m.after_seq);
  p.set_timeout_ms(m.timeout_ms);
  return p.SerializeAsString();
}

std::optional<messages::CameraRequest> DecodeCameraRequest(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::CameraRequest>(bytes, why);
  if (!p) return std::nullopt;
  messages::CameraRequest m;
  switch (p->what()) {
    case pb::CameraRequest::WHAT_FRAME: m.what = messages::CameraRequest::What::kFrame; break;
    case pb::CameraRequest::WHAT_ZONE: m.what = messages::CameraRequest::What::kZone; break;
    default:
      if (why) *why = "camera request for " + std::to_string(static_cast<int>(p->what())) + ", expected FRAME (1) or ZONE (2)";
      return std::nullopt;
  }
  m.after_seq = p->after_seq();
  m.timeout_ms = p->timeout_ms();
  return m;
}

std::string Encode(const messages::CameraReply& m) {
  pb::CameraReply p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_node_id(m.node_id);
  p.set_error(m.error);
  p.set_seq(m.seq);
  p.set_t_capture_ns(m.t_capture_ns);
  p.set_image_width(m.image_width);
  p.set_image_height(m.image_height);
  p.set_png(m.png);
  p.set_zone_yaml(m.zone_yaml);
  p.set_field_yaml(m.field_yaml);
  return p.SerializeAsString();
}

std::optional<messages::CameraReply> DecodeCameraReply(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::CameraReply>(bytes, why);
  if (!p) return std::nullopt;
  return messages::CameraReply{p->node_id(), p->error(),      p->seq(),       p->t_capture_ns(), p->image_width(),
                               p->image_height(), p->png(), p->zone_yaml(), p->field_yaml()};
}

std::string Encode(const messages::Preview& m) {
  pb::Preview p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_node_id(m.node_id);
  p.set_seq(m.seq);
  p.set_t_capture_ns(m.t_capture_ns);
  p.set_image_width(m.image_width);
  p.set_image_height(m.image_height);
  p.set_jpeg(m.jpeg);
  for (const auto& t : m.tags) {
    auto* q = p.add_tags();
    q->set_tag_id(t.tag);
    for (const double v : t.corners_px) q->add_corners_px(v);
    q->set_robot(t.robot);
  }
  return p.SerializeAsString();
}

std::optional<messages::Preview> DecodePreview(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::Preview>(bytes, why);
  if (!p) return std::nullopt;
  messages::Preview m{p->node_id(), p->seq(), p->t_capture_ns(), p->image_width(), p->image_height(), p->jpeg(), {}};
  for (const auto& q : p->tags()) {
    messages::TagOutline t;
    if (!GetOutline(q, &t, why)) return std::nullopt;
    m.tags.push_back(std::move(t));
  }
  return m;
}

std::string Encode(const messages::SiteRequest& m) {
  pb::SiteRequest p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_node_id(m.node_id);
  p.set_have_revision(m.have_revision);
  return p.SerializeAsString();
}

std::optional<messages::SiteRequest> DecodeSiteRequest(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::SiteRequest>(bytes, why);
  if (!p) return std::nullopt;
  if (p->node_id().empty()) {
    if (why) *why = "site request without a node_id";
    return std::nullopt;
  }
  return messages::SiteRequest{p->node_id(), p->have_revision()};
}

std::string Encode(const messages::SiteReply& m) {
  pb::SiteReply p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_revision(m.revision);
  p.set_error(m.error);
  p.set_unchanged(m.unchanged);
  for (const auto& f : m.files) {
    auto* q = p.add_files();
    q->set_path(f.path);
    q->set_content(f.content);
  }
  return p.SerializeAsString();
}

std::optional<messages::SiteReply> DecodeSiteReply(const std::string& bytes, std::string* why) {
  const auto p = Parse<pb::SiteReply>(bytes, why);
  if (!p) return std::nullopt;
  messages::SiteReply m{p->revision(), p->error(), p->unchanged(), {}};
  for (const auto& q : p->files()) {
    // Site paths are relative and stay inside the site: a receiver writes them under its cache.
    const std::string& path = q.path();
    if (path.empty() || path.front() == '/' || path == ".." || path.rfind("../", 0) == 0 ||
        path.find("/../") != std::string::npos || (path.size() >= 3 && path.compare(path.size() - 3, 3, "/..") == 0)) {
      if (why) *why = "site file path '" + path + "' is not a relative path inside the site";
      return std::nullopt;
    }
    m.files.push_back({path, q.content()});
  }
  return m;
}

}  // namespace birdseye::wire
