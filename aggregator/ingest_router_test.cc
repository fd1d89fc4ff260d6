#include "aggregator/ingest_router.h"

#include <map>

#include <gtest/gtest.h>

#include "core/wire/wire.h"

namespace birdseye::aggregator {
namespace {

field::FieldLayout Layout() {
  field::FieldLayout f;
  f.robots.push_back({"r1", 100, 0.1, 0.12, 0, 0.09});
  f.robots.push_back({"r2", 101, 0.1, 0.08, 0, 0.09});
  return f;
}

struct Recorded {
  std::string topic, schema;
  int64_t log_ns, publish_ns;
  std::string bytes;
};

// The sinks as vectors, so a test sees exactly what would be logged and sent.
struct Capture {
  std::vector<Recorded> recorded;
  std::vector<std::pair<std::string, std::string>> published;
  IngestSinks Sinks() {
    IngestSinks s;
    s.record = [this](const std::string& topic, wire::SchemaId schema, int64_t log_ns, int64_t pub_ns, const std::string& b) {
      recorded.push_back({topic, wire::ToString(schema), log_ns, pub_ns, b});
    };
    s.publish = [this](const std::string& topic, const std::string& b) { published.emplace_back(topic, b); };
    return s;
  }
  std::vector<Recorded> On(const std::string& topic) const {
    std::vector<Recorded> out;
    for (const auto& r : recorded) {
      if (r.topic == topic) out.push_back(r);
    }
    return out;
  }
  std::vector<std::string> Sent(const std::string& topic) const {
    std::vector<std::string> out;
    for (const auto& [t, b] : published) {
      if (t == topic) out.push_back(b);
    }
    return out;
  }
};

std::string FrameBytes(const std::string& node, int64_t t_capture_ns, double x, double y, int tag = 100, const std::string& robot = "r1") {
  messages::ZoneFrame f;
  f.node_id = node;
  f.t_capture_ns = t_capture_ns;
  f.t_sent_ns = t_capture_ns;
  messages::Detection d;
  d.tag = tag;
  d.robot = robot;
  d.x = x;
  d.y = y;
  d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
  d.yaw_var = 1e-4;
  f.detections.push_back(d);
  return wire::Encode(f);
}

messages::WorldState World(const std::string& bytes) {
  std::string why;
  const auto w = wire::DecodeWorldState(bytes, &why);
  EXPECT_TRUE(w) << why;
  return w ? *w : messages::WorldState{};
}

TEST(IngestRouter, AFrameIsRecordedFusedAndItsTrackPublished) {
  Capture c;
  IngestRouter router(Layout(), {}, {}, c.Sinks());
  const std::string frame = FrameBytes("a", 1'000'000'000, 1.25, -0.5);
  router.Handle(wire::kTopicFrame, frame, 1'004'000'000);
  const auto frames = c.On(wire::kTopicFrame);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].bytes, frame);  // recorded as received
  EXPECT_EQ(frames[0].schema, "ZoneFrame");
  EXPECT_EQ(frames[0].log_ns, 1'004'000'000);  // at receipt
  EXPECT_EQ(frames[0].publish_ns, 1'004'000'000);
  const auto tracks = c.Sent(wire::kTopicTrack);
  ASSERT_EQ(tracks.size(), 1u);
  const auto w = World(tracks[0]);
  EXPECT_EQ(w.t_ns, 1'000'000'000);  // the capture instant
  ASSERT_EQ(w.tracks.size(), 1u);
  EXPECT_EQ(w.tracks[0].robot, "r1");
  EXPECT_EQ(w.tracks[0].tag, 100);
  EXPECT_DOUBLE_EQ(w.tracks[0].x, 1.25);  // the first measurement initialises the filter
  EXPECT_DOUBLE_EQ(w.tracks[0].y, -0.5);
  const auto logged = c.On(wire::kTopicTrack);
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_EQ(logged[0].bytes, tracks[0]);
  EXPECT_EQ(logged[0].schema, "WorldState");
  EXPECT_EQ(logged[0].log_ns, 1'000'000'000);
  // The first sighting is an event, logged and sent.
  ASSERT_EQ(c.On(wire::kTopicEvent).size(), 1u);
  std::string why;
  EXPECT_EQ(wire::DecodeEvent(c.Sent(wire::kTopicEvent).at(0), &why)->kind, messages::EventKind::kTrackNew);
  const auto s = router.summary();
  EXPECT_EQ(s.messages, 1u);
  EXPECT_EQ(s.frames, 1u);
  EXPECT_EQ(s.malformed, 0u);
  EXPECT_EQ(s.core.detections, 1u);
  EXPECT_EQ(s.recorded, 3u);  // frame, track, event
}

TEST(IngestRouter, ABeliefIsStampedRecordedAndRepublished) {
  Capture c;
  IngestRouter router(Layout(), {}, {}, c.Sinks());
  messages::Belief b;
  b.robot = "r2";
  b.t_ns = 7'000'000'000;
  b.has_pose = true;
  b.x = 0.5;
  b.y = 0.25;
  b.yaw = 0.1;
  router.Handle(wire::kTopicBelief, wire::Encode(b), 7'020'000'000);
  const auto logged = c.On(wire::kTopicBelief);
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_EQ(logged[0].log_ns, 7'020'000'000);
  std::string why;
  const auto back = wire::DecodeBelief(logged[0].bytes, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(back->t_received_ns, 7'020'000'000);
  EXPECT_EQ(back->t_ns, 7'000'000'000);
  EXPECT_EQ(back->robot, "r2");
  EXPECT_DOUBLE_EQ(back->x, 0.5);
  ASSERT_EQ(c.Sent(wire::kTopicBelief).size(), 1u);
  EXPECT_EQ(c.Sent(wire::kTopicBelief)[0], logged[0].bytes);
  EXPECT_EQ(router.summary().beliefs, 1u);
}

TEST(IngestRouter, AStatusClockOffsetCorrectsTheNextFramesCaptureTime) {
  Capture c;
  IngestRouter router(Layout(), {}, {}, c.Sinks());
  messages::NodeStatus s;
  s.node_id = "a";
  s.clock_offset_ns = 250'000'000;  // aggregator minus node: the node's clock is 0.25 s behind
  s.calibration_id = "cal-7";
  const std::string status = wire::Encode(s);
  router.Handle(wire::kTopicStatus, status, 1'000'000'000);
  ASSERT_EQ(c.On(wire::kTopicStatus).size(), 1u);
  EXPECT_EQ(c.On(wire::kTopicStatus)[0].bytes, status);
  EXPECT_EQ(c.Sent(wire::kTopicStatus).size(), 1u);
  router.Handle(wire::kTopicFrame, FrameBytes("a", 2'000'000'000, 1, 1), 2'300'000'000);
  const auto w = World(c.Sent(wire::kTopicTrack).at(0));
  EXPECT_EQ(w.t_ns, 2'250'000'000);
  EXPECT_EQ(w.tracks.at(0).last_seen_ns, 2'250'000'000);
  // Another node's frames are not moved.
  router.Handle(wire::kTopicFrame, FrameBytes("b", 2'400'000'000, 1, 1, 101, "r2"), 2'410'000'000);
  EXPECT_EQ(World(c.Sent(wire::kTopicTrack).at(1)).t_ns, 2'400'000'000);
  // The zone's health carries the offset and the calibration.
  const auto world = router.Tick(2'500'000'000);
  ASSERT_EQ(world.zones.size(), 2u);
  EXPECT_EQ(world.zones[0].node_id, "a");
  EXPECT_EQ(world.zones[0].clock_offset_ns, 250'000'000);
  EXPECT_EQ(world.zones[0].calibration_id, "cal-7");
}

TEST(IngestRouter, GarbageAndUnknownTopicsAreCountedNotRecorded) {
  Capture c;
  IngestRouter router(Layout(), {}, {}, c.Sinks());
  router.Handle(wire::kTopicFrame, "\x08\x96\x01\x12\xff", 1);
  router.Handle(wire::kTopicStatus, "not protobuf at all \xff\xff", 2);
  router.Handle(wire::kTopicBelief, "", 3);  // decodes to a belief without a robot: refused
  router.Handle("birdseye/nonsense", FrameBytes("a", 0, 1, 1), 4);
  router.HandleMalformed("expected 2 message parts, got 3", 5);
  EXPECT_FALSE(router.HandlePing("\xff\xff\xff", 6, 7));
  const auto s = router.summary();
  EXPECT_EQ(s.messages, 5u);
  EXPECT_EQ(s.malformed, 6u);
  EXPECT_EQ(s.unknown_topics, 1u);
  EXPECT_EQ(s.frames, 0u);
  EXPECT_EQ(s.core.frames, 0u);
  EXPECT_EQ(s.recorded, 0u);
  EXPECT_TRUE(c.recorded.empty());
  EXPECT_TRUE(c.published.empty());
}

TEST(IngestRouter, APingIsAnsweredWithTheGivenTimes) {
  IngestRouter router(Layout(), {}, {}, {});
  wire::Ping p;
  p.node_id = "a";
  p.id = 42;
  p.t1_node_ns = 100;
  const auto reply = router.HandlePing(wire::Encode(p), 5'000, 5'100);
  ASSERT_TRUE(reply);
  std::string why;
  const auto back = wire::DecodePing(*reply, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(back->id, 42u);
  EXPECT_EQ(back->t1_node_ns, 100);
  EXPECT_EQ(back->t2_aggregator_ns, 5'000);
  EXPECT_EQ(back->t3_aggregator_ns, 5'100);
  EXPECT_EQ(router.summary().pings, 1u);
}

TEST(IngestRouter, TickPublishesTheWorldAndRecordsTheFoxgloveTopics) {
  Capture c;
  IngestRouterOptions ro;
  ro.scene_rate_hz = 5;  // one /map per 0.2 s
  IngestRouter router(Layout(), {}, ro, c.Sinks());
  for (int i = 0; i < 4; ++i) {
    const int64_t t = i * 33'333'333;
    router.Handle(wire::kTopicFrame, FrameBytes("a", t, 0.1 * i, 0), t + 1'000'000);
    router.Handle(wire::kTopicFrame, FrameBytes("a", t, 2, 0.1 * i, 101, "r2"), t + 1'000'000);
  }
  const int64_t t0 = 200'000'000;
  for (int k = 0; k < 8; ++k) router.Tick(t0 + k * 33'333'333);  // 0.2 .. 0.433 s
  const auto sent = c.Sent(wire::kTopicWorld);
  ASSERT_EQ(sent.size(), 8u);
  const auto w = World(sent[0]);
  EXPECT_EQ(w.t_ns, t0);
  EXPECT_EQ(w.seq, 0u);
  ASSERT_EQ(w.tracks.size(), 2u);
  EXPECT_EQ(w.tracks[0].robot, "r1");
  EXPECT_EQ(w.tracks[1].robot, "r2");
  EXPECT_EQ(World(sent[7]).seq, 7u);
  const auto logged = c.On(wire::kTopicWorld);
  ASSERT_EQ(logged.size(), 8u);
  EXPECT_EQ(logged[0].bytes, sent[0]);
  EXPECT_EQ(logged[0].log_ns, t0);
  EXPECT_EQ(c.On("/robots/r1/pose").size(), 8u);
  EXPECT_EQ(c.On("/robots/r2/pose").size(), 8u);
  EXPECT_EQ(c.On("/robots/r1/pose")[0].schema, "PoseInFrame");
  EXPECT_EQ(c.On("/tf").size(), 16u);
  EXPECT_EQ(c.On("/tf")[0].schema, "FrameTransform");
  // /map at the first tick and again at the first tick 0.2 s or more later (the 8th: the 7th
  // falls 2 ns short).
  const auto scenes = c.On("/map");
  ASSERT_EQ(scenes.size(), 2u);
  EXPECT_EQ(scenes[0].log_ns, t0);
  EXPECT_EQ(scenes[1].log_ns, t0 + 7 * 33'333'333);
  EXPECT_EQ(scenes[0].schema, "SceneUpdate");
  // Nothing Foxglove-only goes to subscribers.
  EXPECT_TRUE(c.Sent("/tf").empty());
  EXPECT_TRUE(c.Sent("/map").empty());
  EXPECT_EQ(router.summary().world_published, 8u);
}

TEST(IngestRouter, ATicksEventsAreRecordedAtTheirTime) {
  Capture c;
  IngestRouter router(Layout(), {}, {}, c.Sinks());
  router.Handle(wire::kTopicFrame, FrameBytes("a", 0, 1, 1), 0);
  router.Tick(100'000'000);
  c.recorded.clear();
  router.Tick(2'500'000'000);  // 2.5 s without frames: zone a stale, r1 lost
  std::map<std::string, int64_t> kinds;
  std::string why;
  for (const auto& r : c.On(wire::kTopicEvent)) {
    const auto e = wire::DecodeEvent(r.bytes, &why);
    ASSERT_TRUE(e) << why;
    kinds[messages::ToString(e->kind)] = r.log_ns;
  }
  EXPECT_EQ(kinds, (std::map<std::string, int64_t>{{"track_lost", 2'500'000'000}, {"zone_stale", 2'500'000'000}}));
}

}  // namespace
}  // namespace birdseye::aggregator
