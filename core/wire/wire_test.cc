#include "core/wire/wire.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "proto/birdseye.pb.h"

namespace birdseye::wire {
namespace {

namespace pb = ::birdseye::v1;

// Every field of a message and of the messages inside it (the first of a repeated one) holds a
// non-default value (proto3 writes only those), so a sample that passes exercises every field the
// schema has, and a field the encoder forgets shows here. Repeated fields must be non-empty.
void ExpectEveryFieldSet(const google::protobuf::Message& m, const std::string& path = "") {
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    const std::string name = path + f->name();
    if (f->is_repeated()) {
      ASSERT_GT(r->FieldSize(m, f), 0) << name << " is empty";
      if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) {
        ExpectEveryFieldSet(r->GetRepeatedMessage(m, f, 0), name + "[0].");
      }
    } else {
      EXPECT_TRUE(r->HasField(m, f)) << name << " is not set (default value)";
      if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE && r->HasField(m, f)) {
        ExpectEveryFieldSet(r->GetMessage(m, f), name + ".");
      }
    }
  }
}

template <typename P>
void ExpectEveryFieldSet(const std::string& bytes) {
  P p;
  ASSERT_TRUE(p.ParseFromString(bytes));
  ExpectEveryFieldSet(p);
}

// m comes back whole (every field equal) from Encode and decode.
template <typename M>
void ExpectRoundTripsWhole(const M& m, std::optional<M> (*decode)(const std::string&, std::string*), const std::string& label = "") {
  std::string why;
  const auto back = decode(Encode(m), &why);
  ASSERT_TRUE(back) << label << ": " << why;
  EXPECT_EQ(*back, m) << label;
}

// Distinct non-default values everywhere, so that a forgotten or swapped field fails.
messages::Detection SampleDetection(int tag) {
  messages::Detection d;
  d.tag = tag;
  d.robot = "r" + std::to_string(tag);
  for (int k = 0; k < 4; ++k) d.corners_px[k] = Eigen::Vector2d(100.25 + k, 200.5 - k);
  d.decision_margin = 87.5f;
  d.hamming = 1;
  d.x = 1.234567891234;
  d.y = -0.5;
  d.yaw = 3.1;
  d.cov_xy << 1e-8, 2e-9, 5e-9, 3e-8;  // not symmetric: a transposed matrix fails
  d.yaw_var = 4e-6;
  d.tag_height = 0.12;
  d.t_capture_ns = 1'700'000'000'012'345'678;
  return d;
}

messages::ZoneFrame SampleFrame() {
  messages::ZoneFrame f;
  f.node_id = "zone3";
  f.seq = 42;
  f.t_capture_ns = 1'700'000'000'123'456'789;
  f.t_sent_ns = f.t_capture_ns + 9'000'000;
  f.image_width = 1280;
  f.image_height = 720;
  f.detections = {SampleDetection(101), SampleDetection(102)};
  f.detections[1].x = 2.5;
  f.detections[1].hamming = 2;
  f.known_tags = {1, 3, 7};
  f.detect_ms = 12.5;
  f.map_ms = 0.25;
  return f;
}

messages::NodeStatus SampleStatus() {
  messages::NodeStatus s;
  s.node_id = "zone1";
  s.t_sent_ns = 1'700'000'000'000'000'001;
  s.fps = 29.9;
  s.capture_to_result_ms = 41.5;
  s.detect_ms = 12.25;
  s.map_ms = 0.75;
  s.frames = 1000;
  s.dropped_frames = 3;
  s.dropped_messages = 5;
  s.cpu_temperature_c = 61.5;
  s.load_1m = 0.42;
  s.camera_state = messages::CameraState::kNoFrames;
  s.calibration_id = "abc";
  s.calibration_residual_px = 0.31;
  s.clock_offset_ns = -1234567;
  s.clock_rtt_ms = 0.9;
  s.source_reopens = 2;
  s.source_error = "gst: pipeline error: Could not open device";
  s.version = "birdseye-node 0.1.0 (git 8242bbf)";
  s.config_source = "site";
  s.config_error = "zones/zone1.yaml: camera.fx_fy_cx_cy: expected 4 numbers";
  s.site_revision = "5f2a9c";
  s.drift_mm = 3.25;
  s.drift_floor_mm = 4.5;
  s.drift_px = 1.75;
  s.drift_tags = 9;
  s.reregistrations = 1;
  s.uptime_s = 86400.5;
  s.serve_endpoint = "tcp://pi-zone1:5560";
  s.bad_frames = 4;
  s.floor_sigma_mm = 0.21;
  s.floor_sigma_worst_mm = 0.64;
  return s;
}

messages::Track SampleTrack(const std::string& robot, int tag) {
  messages::Track t;
  t.robot = robot;
  t.tag = tag;
  t.x = 1.5;
  t.y = -2.25;
  t.yaw = -0.75;
  t.vx = 0.9;
  t.vy = -0.1;
  t.yaw_rate = 0.33;
  t.cov_xy << 1e-6, 2e-7, 3e-7, 4e-6;
  t.yaw_var = 2e-5;
  t.state = messages::TrackState::kCoasting;
  t.last_seen_ns = 4'900'000'000;
  t.zones = {"zone1", "zone2"};
  return t;
}

messages::WorldState SampleWorld() {
  messages::WorldState w;
  w.t_ns = 5'000'000'000;
  w.seq = 7;
  w.tracks = {SampleTrack("r1", 100), SampleTrack("r2", 101)};
  w.tracks[1].state = messages::TrackState::kConfirmed;
  w.tracks[1].x = 3.5;
  w.zones = {{"zone1", true, 14.5, 4'000'000'000, 1000, "abc", 77, 12.5, 0.4, true, 3.5, 4.25, 1.5, "zones/zone1.yaml: name: missing"},
             {"zone2", false, 29.5, 4'900'000'000, -20, "def", 78, 13.5, 0.6, false, 0.5, 0.25, 0.125, ""}};
  w.aggregator_version = "birdseye-aggregator 0.1.0 (git 8242bbf-dirty)";
  return w;
}

messages::Belief SampleBelief() {
  messages::Belief b;
  b.robot = "r2";
  b.t_ns = 123456789;
  b.t_received_ns = 123456999;
  b.has_pose = true;
  b.x = 1.25;
  b.y = -0.5;
  b.yaw = 3.0;
  b.objects = {{"r1", 2.0, 3.0}, {"ball", 0.1, 0.2}};
  return b;
}

// An event as another sender (or an older birdseye) might write it: only version and kind.
std::string RawEvent(const std::string& kind, int version = pb::SCHEMA_VERSION_1) {
  pb::Event p;
  p.set_schema_version(static_cast<pb::SchemaVersion>(version));
  p.set_kind(kind);
  return p.SerializeAsString();
}

messages::Event SampleEvent(messages::EventKind kind) { return {9'000'000'001, kind, "r1", "left parking after 2.5 s", "parking", 2.5}; }

TEST(Wire, ZoneFrameRoundTripsWhole) {
  ExpectEveryFieldSet<pb::ZoneFrame>(Encode(SampleFrame()));
  ExpectRoundTripsWhole(SampleFrame(), &DecodeZoneFrame);
}

TEST(Wire, NodeStatusRoundTripsWholeInEveryCameraState) {
  const auto s = SampleStatus();
  ExpectEveryFieldSet<pb::NodeStatus>(Encode(s));
  for (const auto state : {messages::CameraState::kUnknown, messages::CameraState::kOk, messages::CameraState::kNoFrames, messages::CameraState::kEnded,
                           messages::CameraState::kReopening}) {
    auto t = s;
    t.camera_state = state;
    ExpectRoundTripsWhole(t, &DecodeNodeStatus, std::to_string(static_cast<int>(state)));
  }
}

TEST(Wire, NodeStatusKeepsUnknownTemperatureAndLoadAsNaN) {
  auto s = SampleStatus();
  s.cpu_temperature_c = std::numeric_limits<double>::quiet_NaN();
  s.load_1m = std::numeric_limits<double>::quiet_NaN();
  std::string why;
  auto u = DecodeNodeStatus(Encode(s), &why);
  ASSERT_TRUE(u) << why;
  EXPECT_TRUE(std::isnan(u->cpu_temperature_c));
  EXPECT_TRUE(std::isnan(u->load_1m));
  // NaN never compares equal; the rest must.
  u->cpu_temperature_c = s.cpu_temperature_c = 1;
  u->load_1m = s.load_1m = 2;
  EXPECT_EQ(*u, s);
}

TEST(Wire, WorldStateRoundTripsWholeInEveryTrackState) {
  const auto w = SampleWorld();
  ExpectEveryFieldSet<pb::WorldState>(Encode(w));
  for (const auto state : {messages::TrackState::kTentative, messages::TrackState::kConfirmed, messages::TrackState::kCoasting, messages::TrackState::kLost}) {
    auto v = w;
    v.tracks[0].state = state;
    ExpectRoundTripsWhole(v, &DecodeWorldState, messages::ToString(state));
  }
}

TEST(Wire, EventRoundTripsWholeForEveryKind) {
  ExpectEveryFieldSet<pb::Event>(Encode(SampleEvent(messages::EventKind::kRegionLeave)));
  for (const auto kind : messages::kAllEventKinds) ExpectRoundTripsWhole(SampleEvent(kind), &DecodeEvent, messages::ToString(kind));
}

// The wire keeps the strings recordings made before the enum hold.
TEST(Wire, EventKindsAreTheirRecordedStrings) {
  const std::pair<const char*, messages::EventKind> recorded[] = {
      {"zone_stale", messages::EventKind::kZoneStale},     {"zone_back", messages::EventKind::kZoneBack},
      {"track_new", messages::EventKind::kTrackNew},       {"track_lost", messages::EventKind::kTrackLost},
      {"handover", messages::EventKind::kHandover},        {"dropped", messages::EventKind::kDropped},
      {"region_enter", messages::EventKind::kRegionEnter}, {"region_leave", messages::EventKind::kRegionLeave},
      {"line_cross", messages::EventKind::kLineCross},     {"contact", messages::EventKind::kContact},
      {"contact_end", messages::EventKind::kContactEnd},   {"camera_moved", messages::EventKind::kCameraMoved},
      {"camera_settled", messages::EventKind::kCameraSettled}, {"camera_reregistered", messages::EventKind::kCameraReregistered},
      {"config_refused", messages::EventKind::kConfigRefused}, {"config_applied", messages::EventKind::kConfigApplied}};
  EXPECT_EQ(std::size(recorded), messages::kAllEventKinds.size());
  for (const auto& [name, kind] : recorded) {
    std::string why;
    const auto e = DecodeEvent(RawEvent(name), &why);
    ASSERT_TRUE(e) << name << ": " << why;
    EXPECT_EQ(e->kind, kind) << name;
    pb::Event q;
    ASSERT_TRUE(q.ParseFromString(Encode(*e)));
    EXPECT_EQ(q.kind(), name);
  }
}

TEST(Wire, EventOfAnUnknownKindIsKeptByItsName) {
  // Kinds a newer birdseye may add (or near misses) decode as kOther with the name as sent, and
  // encode back to the same name: an older reader shows and re-records them, never drops them.
  for (const char* name : {"teleport", "Zone_Stale", "contact ", "other"}) {
    std::string why;
    const auto e = DecodeEvent(RawEvent(name), &why);
    ASSERT_TRUE(e) << name << ": " << why;
    EXPECT_EQ(e->kind, messages::EventKind::kOther) << name;
    EXPECT_EQ(e->kind_name, name);
    EXPECT_EQ(messages::KindName(*e), name);
    const auto again = DecodeEvent(Encode(*e), &why);
    ASSERT_TRUE(again) << why;
    EXPECT_EQ(*again, *e);
  }
  // A known kind carries no name of its own.
  std::string why;
  const auto known = DecodeEvent(RawEvent("line_cross"), &why);
  ASSERT_TRUE(known) << why;
  EXPECT_EQ(known->kind, messages::EventKind::kLineCross);
  EXPECT_EQ(known->kind_name, "");
  // Without any kind it is no event.
  EXPECT_FALSE(DecodeEvent(RawEvent(""), &why));
  EXPECT_EQ(why, "event without a kind");
}

TEST(Wire, BeliefRoundTripsWhole) {
  const auto b = SampleBelief();
  ExpectEveryFieldSet<pb::Belief>(Encode(b));
  ExpectRoundTripsWhole(b, &DecodeBelief);
  std::string why;
  EXPECT_EQ(DecodeBelief(Encode(b), &why)->Time(), 123456789);
  auto untimed = b;
  untimed.t_ns = 0;
  EXPECT_EQ(DecodeBelief(Encode(untimed), &why)->Time(), 123456999);
}

TEST(Wire, BeliefWithoutNameOrFiniteCoordinatesIsRejected) {
  std::string why;
  messages::Belief nameless = SampleBelief();
  nameless.robot.clear();
  EXPECT_FALSE(DecodeBelief(Encode(nameless), &why));
  EXPECT_NE(why.find("robot name"), std::string::npos);
  messages::Belief nan = SampleBelief();
  nan.objects[0].x = std::nan("");
  EXPECT_FALSE(DecodeBelief(Encode(nan), &why));
  EXPECT_NE(why.find("'r1'"), std::string::npos);
  messages::Belief lost = SampleBelief();
  lost.yaw = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(DecodeBelief(Encode(lost), &why));
  EXPECT_NE(why.find("pose is not finite"), std::string::npos);
  lost.has_pose = false;  // the pose is not read then
  EXPECT_TRUE(DecodeBelief(Encode(lost), &why)) << why;
}

TEST(Wire, PingRoundTripsWhole) {
  const Ping p{"zone1", 5, 1'700'000'000'000'000'010, 1'700'000'000'000'000'020, 1'700'000'000'000'000'030};
  ExpectEveryFieldSet<pb::Ping>(Encode(p));
  ExpectRoundTripsWhole(p, &DecodePing);
}

// A sender that gives no corners and no covariance: both decode as zeros.
TEST(Wire, DetectionWithoutCornersOrCovarianceDecodesAsZeros) {
  pb::ZoneFrame p;
  p.set_schema_version(pb::SCHEMA_VERSION_1);
  p.set_node_id("zone1");
  p.add_detections()->set_tag_id(5);
  std::string why;
  const auto f = DecodeZoneFrame(p.SerializeAsString(), &why);
  ASSERT_TRUE(f) << why;
  ASSERT_EQ(f->detections.size(), 1u);
  messages::Detection expected;
  expected.tag = 5;
  for (const auto& c : expected.corners_px) EXPECT_EQ(c, Eigen::Vector2d::Zero());
  EXPECT_EQ(f->detections[0], expected);
}

TEST(Wire, GarbageTruncatedAndWrongVersionAreRejectedWithAReason) {
  std::string why;
  EXPECT_FALSE(DecodeZoneFrame("\xff\xff\xff\xff garbage", &why));
  EXPECT_NE(why.find("malformed"), std::string::npos);
  const std::string good = Encode(SampleFrame());
  EXPECT_FALSE(DecodeZoneFrame(good.substr(0, good.size() / 2), &why));
  // An empty message parses but has version 0.
  EXPECT_FALSE(DecodeWorldState("", &why));
  EXPECT_NE(why.find("schema version 0"), std::string::npos);
  EXPECT_FALSE(DecodeEvent(RawEvent("zone_stale", 2), &why));
  EXPECT_NE(why.find("schema version 2, expected 1"), std::string::npos) << why;
  messages::ZoneFrame nameless = SampleFrame();
  nameless.node_id.clear();
  EXPECT_FALSE(DecodeZoneFrame(Encode(nameless), &why));
  EXPECT_NE(why.find("node_id"), std::string::npos);
}

TEST(Wire, InconsistentDetectionsAndTracksAreRejectedWithAReason) {
  pb::ZoneFrame f;
  ASSERT_TRUE(f.ParseFromString(Encode(SampleFrame())));
  f.mutable_detections(1)->add_corners_px(1.0);
  std::string why;
  EXPECT_FALSE(DecodeZoneFrame(f.SerializeAsString(), &why));
  EXPECT_NE(why.find("tag 102 has 9 corner numbers, expected 8"), std::string::npos) << why;

  ASSERT_TRUE(f.ParseFromString(Encode(SampleFrame())));
  f.mutable_detections(0)->set_y(std::nan(""));
  EXPECT_FALSE(DecodeZoneFrame(f.SerializeAsString(), &why));
  EXPECT_NE(why.find("tag 101 has a non-finite pose"), std::string::npos) << why;

  pb::WorldState w;
  ASSERT_TRUE(w.ParseFromString(Encode(SampleWorld())));
  w.mutable_tracks(1)->mutable_cov_xy()->RemoveLast();
  EXPECT_FALSE(DecodeWorldState(w.SerializeAsString(), &why));
  EXPECT_NE(why.find("track r2: cov_xy needs 4 numbers"), std::string::npos) << why;
}

messages::CameraReply SampleCameraReply() {
  return {"zone2", "no frame within 500 ms", 17, 1'700'000'000'000'000'777, 960, 540, std::string("\x89PNG\r\n\x1a\n\0\x01", 10),
          "name: zone2\n", "tag_family: tag36h11\n"};
}

messages::Preview SamplePreview() {
  messages::Preview p{"zone2", 18, 1'700'000'000'000'000'999, 960, 540, std::string("\xff\xd8\xff\0\x10", 5), {}};
  p.tags = {{101, {1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5, 8.5}, true}, {3, {10, 20, 30, 40, 50, 60, 70, 80}, false}};
  return p;
}

messages::SiteReply SampleSiteReply() {
  return {"9c41e0", "no zones/zone7.yaml in /etc/birdseye/site", true,
          {{"field.yaml", "tag_family: tag36h11\n"}, {"zones/zone3.yaml", std::string("name: zone3\n\0", 13)}}};
}

TEST(Wire, CameraServiceMessagesRoundTripWhole) {
  const messages::CameraRequest zone{messages::CameraRequest::What::kZone, 41, 500};
  ExpectEveryFieldSet<pb::CameraRequest>(Encode(zone));
  ExpectRoundTripsWhole(zone, &DecodeCameraRequest);
  ExpectRoundTripsWhole(messages::CameraRequest{messages::CameraRequest::What::kFrame, 0, 0}, &DecodeCameraRequest);
  ExpectEveryFieldSet<pb::CameraReply>(Encode(SampleCameraReply()));
  ExpectRoundTripsWhole(SampleCameraReply(), &DecodeCameraReply);
  ExpectEveryFieldSet<pb::Preview>(Encode(SamplePreview()));
  ExpectRoundTripsWhole(SamplePreview(), &DecodePreview);
}

TEST(Wire, SiteServiceMessagesRoundTripWhole) {
  const messages::SiteRequest request{"zone3", "77aa01"};
  ExpectEveryFieldSet<pb::SiteRequest>(Encode(request));
  ExpectRoundTripsWhole(request, &DecodeSiteRequest);
  ExpectEveryFieldSet<pb::SiteReply>(Encode(SampleSiteReply()));
  ExpectRoundTripsWhole(SampleSiteReply(), &DecodeSiteReply);
}

TEST(Wire, BadServiceMessagesAreRejectedWithAReason) {
  std::string why;
  pb::CameraRequest unknown;
  unknown.set_schema_version(pb::SCHEMA_VERSION_1);
  EXPECT_FALSE(DecodeCameraRequest(unknown.SerializeAsString(), &why));
  EXPECT_NE(why.find("expected FRAME (1) or ZONE (2)"), std::string::npos) << why;

  pb::Preview p;
  ASSERT_TRUE(p.ParseFromString(Encode(SamplePreview())));
  p.mutable_tags(1)->add_corners_px(1.0);
  EXPECT_FALSE(DecodePreview(p.SerializeAsString(), &why));
  EXPECT_NE(why.find("tag 3 has 9 corner numbers, expected 8"), std::string::npos) << why;
  ASSERT_TRUE(p.ParseFromString(Encode(SamplePreview())));
  p.mutable_tags(0)->set_corners_px(2, std::nan(""));
  EXPECT_FALSE(DecodePreview(p.SerializeAsString(), &why));
  EXPECT_NE(why.find("tag 101 has a non-finite corner"), std::string::npos) << why;

  EXPECT_FALSE(DecodeSiteRequest(Encode(messages::SiteRequest{"", "x"}), &why));
  EXPECT_NE(why.find("without a node_id"), std::string::npos) << why;

  // A site file may not name a place outside the receiver's cache folder.
  for (const char* path : {"/etc/passwd", "../x.yaml", "zones/../../x", "zones/..", "..", ""}) {
    auto reply = SampleSiteReply();
    reply.files[1].path = path;
    EXPECT_FALSE(DecodeSiteReply(Encode(reply), &why)) << path;
    EXPECT_NE(why.find("not a relative path inside the site"), std::string::npos) << path << ": " << why;
  }
  auto fine = SampleSiteReply();
  fine.files[1].path = "zones/zone3..yaml";  // dots inside a name are fine
  EXPECT_TRUE(DecodeSiteReply(Encode(fine), &why)) << why;
}

}  // namespace
}  // namespace birdseye::wire
