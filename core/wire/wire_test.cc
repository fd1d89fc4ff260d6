#include "core/wire/wire.h"

#include <cmath>

#include <gtest/gtest.h>

namespace birdseye::wire {
namespace {

messages::ZoneFrame SampleFrame() {
  messages::ZoneFrame f;
  f.node_id = "zone3";
  f.seq = 42;
  f.t_capture_ns = 1'700'000'000'123'456'789;
  f.t_sent_ns = f.t_capture_ns + 9'000'000;
  f.image_width = 1280;
  f.image_height = 720;
  f.known_tags = {0, 3, 7};
  f.detect_ms = 12.5;
  f.map_ms = 0.25;
  messages::Detection d;
  d.tag = 101;
  d.robot = "r2";
  for (int k = 0; k < 4; ++k) d.corners_px[k] = Eigen::Vector2d(100.25 + k, 200.5 - k);
  d.decision_margin = 87.5f;
  d.hamming = 1;
  d.x = 1.234567891234;
  d.y = -0.5;
  d.yaw = 3.1;
  d.cov_xy << 1e-8, 2e-9, 2e-9, 3e-8;
  d.yaw_var = 4e-6;
  d.tag_height = 0.12;
  f.detections = {d, d};
  f.detections[1].tag = 102;
  return f;
}

TEST(Wire, ZoneFrameRoundTrip) {
  const auto f = SampleFrame();
  std::string why;
  const auto g = DecodeZoneFrame(Encode(f), &why);
  ASSERT_TRUE(g) << why;
  EXPECT_EQ(g->node_id, "zone3");
  EXPECT_EQ(g->seq, 42u);
  EXPECT_EQ(g->t_capture_ns, f.t_capture_ns);
  EXPECT_EQ(g->t_sent_ns, f.t_sent_ns);
  EXPECT_EQ(g->image_width, 1280u);
  EXPECT_EQ(g->known_tags, f.known_tags);
  ASSERT_EQ(g->detections.size(), 2u);
  const auto& d = g->detections[0];
  EXPECT_EQ(d.robot, "r2");
  EXPECT_EQ(d.corners_px[3], f.detections[0].corners_px[3]);
  EXPECT_EQ(d.x, f.detections[0].x);
  EXPECT_EQ(d.cov_xy, f.detections[0].cov_xy);
  EXPECT_EQ(d.tag_height, 0.12);
  EXPECT_EQ(g->detections[1].tag, 102);
}

TEST(Wire, NodeStatusWorldStateEventPingRoundTrip) {
  messages::NodeStatus s;
  s.node_id = "zone1";
  s.fps = 29.9;
  s.frames = 1000;
  s.dropped_frames = 3;
  s.cpu_temperature_c = 61.5;
  s.camera_state = messages::CameraState::kOk;
  s.calibration_id = "abc";
  s.clock_offset_ns = -1234567;
  std::string why;
  const auto s2 = DecodeNodeStatus(Encode(s), &why);
  ASSERT_TRUE(s2) << why;
  EXPECT_EQ(s2->node_id, "zone1");
  EXPECT_EQ(s2->fps, 29.9);
  EXPECT_EQ(s2->dropped_frames, 3u);
  EXPECT_EQ(s2->camera_state, messages::CameraState::kOk);
  EXPECT_EQ(s2->clock_offset_ns, -1234567);

  messages::WorldState w;
  w.t_ns = 5'000'000'000;
  w.seq = 7;
  messages::Track t;
  t.robot = "r1";
  t.tag = 100;
  t.x = 1.5;
  t.vx = 0.9;
  t.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
  t.state = messages::TrackState::kCoasting;
  t.zones = {"zone1", "zone2"};
  w.tracks = {t};
  w.zones = {{"zone1", true, 0.0, 4'000'000'000, 1000, "abc", 77, 12.5, 0.4}};
  const auto w2 = DecodeWorldState(Encode(w), &why);
  ASSERT_TRUE(w2) << why;
  ASSERT_EQ(w2->tracks.size(), 1u);
  EXPECT_EQ(w2->tracks[0].state, messages::TrackState::kCoasting);
  EXPECT_EQ(w2->tracks[0].zones, t.zones);
  EXPECT_EQ(w2->tracks[0].cov_xy, t.cov_xy);
  ASSERT_EQ(w2->zones.size(), 1u);
  EXPECT_TRUE(w2->zones[0].stale);
  EXPECT_EQ(w2->zones[0].frames, 77u);
  EXPECT_EQ(w2->zones[0].capture_to_aggregator_ms, 12.5);
  EXPECT_EQ(w2->zones[0].transport_ms, 0.4);

  const auto e = DecodeEvent(Encode(messages::Event{9, "region_leave", "r1", "left parking after 2.5 s", "parking", 2.5}), &why);
  ASSERT_TRUE(e) << why;
  EXPECT_EQ(e->kind, "region_leave");
  EXPECT_EQ(e->detail, "left parking after 2.5 s");
  EXPECT_EQ(e->other, "parking");
  EXPECT_EQ(e->value, 2.5);

  const auto p = DecodePing(Encode(Ping{"zone1", 5, 10, 20, 30}), &why);
  ASSERT_TRUE(p) << why;
  EXPECT_EQ(p->t3_aggregator_ns, 30);
}

TEST(Wire, BeliefRoundTripAndRejections) {
  messages::Belief b;
  b.robot = "r2";
  b.t_ns = 123456789;
  b.t_received_ns = 123456999;
  b.has_pose = true;
  b.x = 1.25;
  b.y = -0.5;
  b.yaw = 3.0;
  b.objects = {{"r1", 2.0, 3.0}, {"ball", 0.1, 0.2}};
  std::string why;
  const auto d = DecodeBelief(Encode(b), &why);
  ASSERT_TRUE(d) << why;
  EXPECT_EQ(d->robot, "r2");
  EXPECT_EQ(d->t_ns, 123456789);
  EXPECT_EQ(d->t_received_ns, 123456999);
  EXPECT_TRUE(d->has_pose);
  EXPECT_EQ(d->x, 1.25);
  EXPECT_EQ(d->yaw, 3.0);
  ASSERT_EQ(d->objects.size(), 2u);
  EXPECT_EQ(d->objects[1].label, "ball");
  EXPECT_EQ(d->objects[1].y, 0.2);
  EXPECT_EQ(d->Time(), 123456789);
  b.t_ns = 0;
  EXPECT_EQ(DecodeBelief(Encode(b), &why)->Time(), 123456999);

  messages::Belief nameless = b;
  nameless.robot.clear();
  EXPECT_FALSE(DecodeBelief(Encode(nameless), &why));
  EXPECT_NE(why.find("robot name"), std::string::npos);
  messages::Belief nan = b;
  nan.objects[0].x = std::nan("");
  EXPECT_FALSE(DecodeBelief(Encode(nan), &why));
  EXPECT_NE(why.find("'r1'"), std::string::npos);
  EXPECT_TRUE(SchemaFor("Belief"));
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
  messages::ZoneFrame nameless = SampleFrame();
  nameless.node_id.clear();
  EXPECT_FALSE(DecodeZoneFrame(Encode(nameless), &why));
  EXPECT_NE(why.find("node_id"), std::string::npos);
}

TEST(Wire, SchemasCarryTheirDependencies) {
  for (const char* name : {"ZoneFrame", "NodeStatus", "WorldState", "Event", "PoseInFrame", "FrameTransform", "SceneUpdate"}) {
    const auto s = SchemaFor(name);
    ASSERT_TRUE(s) << name;
    EXPECT_FALSE(s->data.empty());
    EXPECT_EQ(s->encoding, "protobuf");
  }
  EXPECT_EQ(SchemaFor("PoseInFrame")->name, "foxglove.PoseInFrame");
  EXPECT_EQ(SchemaFor("WorldState")->name, "birdseye.v1.WorldState");
  // PoseInFrame needs google/protobuf/timestamp.proto and foxglove/geometry.proto inside.
  const std::string data = SchemaFor("PoseInFrame")->data;
  EXPECT_NE(data.find("google/protobuf/timestamp.proto"), std::string::npos);
  EXPECT_NE(data.find("foxglove/geometry.proto"), std::string::npos);
  EXPECT_FALSE(SchemaFor("Nope"));
}

TEST(Wire, FoxgloveMessagesEncode) {
  messages::Track t;
  t.robot = "r1";
  t.x = 1;
  t.y = 2;
  t.yaw = 0.5;
  EXPECT_FALSE(EncodePoseInFrame(t, 1).empty());
  EXPECT_FALSE(EncodeFrameTransform(t, 1).empty());
  field::FieldLayout layout;
  layout.width = 4;
  layout.length = 3;
  layout.floor_tags.push_back({0, 0.1, 0.2, 0.2, 0});
  messages::WorldState w;
  w.tracks = {t};
  EXPECT_GT(EncodeSceneUpdate(layout, w).size(), 50u);
}

}  // namespace
}  // namespace birdseye::wire
