#include "aggregator/ingest_router.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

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
    const int64_t t = i * int64_t{33'333'333};
    router.Handle(wire::kTopicFrame, FrameBytes("a", t, 0.1 * i, 0), t + 1'000'000);
    router.Handle(wire::kTopicFrame, FrameBytes("a", t, 2, 0.1 * i, 101, "r2"), t + 1'000'000);
  }
  const int64_t t0 = 200'000'000;
  for (int k = 0; k < 8; ++k) router.Tick(t0 + k * int64_t{33'333'333});  // 0.2 .. 0.433 s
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
  EXPECT_EQ(scenes[1].log_ns, t0 + 7 * int64_t{33'333'333});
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

// Issue 12's attacks on message content, replayed through the router (no sockets): each ends in
// a refusal counted by reason, and the real robot's track stays on the truth the test builds.

constexpr int64_t kS = 1'000'000'000;
constexpr int64_t kT0 = int64_t{1'797'310'800} * kS;  // a wall-clock-like start, aggregator clock
constexpr int64_t kFrame = 33'333'333;               // 30 Hz, ns

// A floor with tags 1..6 at x = 0, 1, 2 m (y = 0, 1 m), seen by zone "a", and tags 7..12 at
// x = 2, 3, 4 m, seen by zone "b"; robots r1 (tag 100) and r2 (tag 101).
field::FieldLayout Floor() {
  field::FieldLayout f = Layout();
  for (int id = 1; id <= 12; ++id) {
    field::FloorTag t;
    t.id = id;
    t.size = 0.1;
    t.x = (id <= 6 ? 0 : 2) + (id - 1) % 3;
    t.y = ((id - 1) / 3) % 2;
    f.floor_tags.push_back(t);
  }
  return f;
}
const std::vector<int> kTagsA = {1, 2, 3, 4, 5, 6}, kTagsB = {7, 8, 9, 10, 11, 12};

messages::Detection At(double x, double y, int tag = 100) {
  messages::Detection d;
  d.tag = tag;
  d.robot = tag == 100 ? "r1" : "r2";
  d.x = x;
  d.y = y;
  d.cov_xy = Eigen::Matrix2d::Identity() * 4e-6;  // 2 mm
  d.yaw_var = 1e-4;
  return d;
}

std::string Frame(const std::string& node, int64_t t_capture_ns, std::vector<messages::Detection> detections,
                  std::vector<int> known_tags = {}) {
  messages::ZoneFrame f;
  f.node_id = node;
  f.t_capture_ns = t_capture_ns;
  f.t_sent_ns = t_capture_ns;
  f.detections = std::move(detections);
  f.known_tags = std::move(known_tags);
  return wire::Encode(f);
}

std::string Status(const std::string& node, int64_t offset_ns) {
  messages::NodeStatus s;
  s.node_id = node;
  s.clock_offset_ns = offset_ns;
  return wire::Encode(s);
}

uint64_t Refused(const IngestRouter& router, const std::string& reason) {
  const auto s = router.summary();
  const auto it = s.refused.find(reason);
  return it == s.refused.end() ? 0 : it->second;
}

messages::Track TrackOf(const IngestRouter& router, const std::string& robot, int64_t t_ns) {
  messages::Track track;
  EXPECT_TRUE(router.aggregator().TrackAt(robot, t_ns, &track)) << robot;
  return track;
}

TEST(IngestRouterLimits, AFrameAnHourAheadNeitherFreezesNorMovesATrack) {
  Capture c;
  IngestRouter router(Layout(), {}, {}, c.Sinks());
  auto truth_x = [](int64_t t) { return 0.5 + 0.3 * (t - kT0) * 1e-9; };
  int recorded_frames = 0;
  for (int i = 0; i < 90; ++i) {
    const int64_t t = kT0 + i * kFrame;
    router.Handle(wire::kTopicFrame, Frame("a", t, {At(truth_x(t), 0.5)}), t + 5'000'000);
    ++recorded_frames;
    if (i == 30) {
      // One frame stamped an hour ahead, then 200 stamped a minute apart, all arriving now.
      router.Handle(wire::kTopicFrame, Frame("a", t + 3600 * kS, {At(9, 9)}), t + 6'000'000);
      for (int k = 1; k <= 200; ++k) router.Handle(wire::kTopicFrame, Frame("a", t + k * 60 * kS, {At(-k, k)}), t + 6'000'000);
    }
  }
  EXPECT_EQ(Refused(router, "capture_time"), 201u);
  EXPECT_EQ(c.On(wire::kTopicFrame).size(), static_cast<size_t>(recorded_frames));  // the refused not recorded
  for (const auto& r : c.On(wire::kTopicTrack)) EXPECT_LT(std::abs(r.log_ns - kT0), 4 * kS) << "a track logged at a forged time";
  const auto s = router.summary();
  EXPECT_EQ(s.core.too_late, 0u) << "real frames became late";
  EXPECT_EQ(s.core.rejected, 0u);
  const int64_t last = kT0 + 89 * kFrame;
  const auto track = TrackOf(router, "r1", last);
  EXPECT_EQ(track.last_seen_ns, last);
  EXPECT_NEAR(track.x, truth_x(last), 0.005);
  EXPECT_NEAR(track.y, 0.5, 0.005);
  EXPECT_EQ(router.Tick(last + 10'000'000).tracks.at(0).state, messages::TrackState::kConfirmed);
}

TEST(IngestRouterLimits, TenThousandNewNodeIdsLeaveTheStatusMapAndWorldStateBounded) {
  Capture c;
  IngestRouter router(Layout(), {}, {}, c.Sinks());  // --max-zones 64, --zone-forget 60 s
  router.Handle(wire::kTopicStatus, Status("a", 0), kT0);
  router.Handle(wire::kTopicFrame, Frame("a", kT0, {At(1, 1)}), kT0 + 1'000'000);
  for (int k = 0; k < 10000; ++k) router.Handle(wire::kTopicStatus, Status("n" + std::to_string(k), 0), kT0 + 2'000'000 + k * 10'000);
  EXPECT_EQ(Refused(router, "too_many_zones"), 10000u - 63u);
  EXPECT_EQ(router.node_statuses().size(), 64u);
  EXPECT_EQ(c.On(wire::kTopicStatus).size(), 64u);
  // Zone a goes on framing and reporting once a second; the 63 others are never heard again.
  size_t largest = 0;
  for (int second = 1; second <= 70; ++second) {
    const int64_t t = kT0 + second * kS;
    router.Handle(wire::kTopicStatus, Status("a", 0), t);
    router.Handle(wire::kTopicFrame, Frame("a", t, {At(1, 1)}), t + 1'000'000);
    const auto w = router.Tick(t + 2'000'000);
    largest = std::max(largest, w.zones.size() + router.node_statuses().size());
    ASSERT_EQ(w.tracks.size(), 1u);
    if (second >= 2) EXPECT_EQ(w.tracks[0].state, messages::TrackState::kConfirmed) << "at " << second << " s";
    if (second == 30) {
      EXPECT_EQ(w.zones.size(), 64u);
    }
    if (second >= 62) {
      ASSERT_EQ(w.zones.size(), 1u) << "at " << second << " s";
      EXPECT_EQ(w.zones[0].node_id, "a");
      EXPECT_EQ(router.node_statuses().size(), 1u);
    }
  }
  EXPECT_LE(largest, 128u);
  EXPECT_EQ(router.summary().core.zones_forgotten, 63u);
  // Room again: a new node is admitted.
  router.Handle(wire::kTopicStatus, Status("late", 0), kT0 + 71 * kS);
  EXPECT_EQ(router.node_statuses().count("late"), 1u);
  EXPECT_EQ(Refused(router, "too_many_zones"), 10000u - 63u);
}

TEST(IngestRouterLimits, OversizedNamesCountsAndBeliefsAreRefusedNotRecorded) {
  Capture c;
  IngestRouter router(Layout(), {}, {}, c.Sinks());
  const std::string huge(1 << 20, 'x');
  router.Handle(wire::kTopicFrame, Frame(huge, kT0, {At(1, 1)}), kT0);
  router.Handle(wire::kTopicStatus, Status(huge, 0), kT0);
  std::vector<messages::Detection> many(300, At(1, 1));
  router.Handle(wire::kTopicFrame, Frame("a", kT0, many), kT0);
  messages::Belief b;
  b.robot = "r1";
  b.objects.resize(100000, {"ball", 1, 1});
  router.Handle(wire::kTopicBelief, wire::Encode(b), kT0);
  b.objects.clear();
  b.robot = huge;
  router.Handle(wire::kTopicBelief, wire::Encode(b), kT0);
  EXPECT_EQ(Refused(router, "bad_name"), 3u);
  EXPECT_EQ(Refused(router, "too_many_detections"), 1u);
  EXPECT_EQ(Refused(router, "too_many_objects"), 1u);
  EXPECT_TRUE(c.recorded.empty());
  EXPECT_TRUE(c.published.empty());
  EXPECT_TRUE(router.node_statuses().empty());
  const auto w = router.Tick(kT0 + 1);
  EXPECT_TRUE(w.zones.empty());
  EXPECT_TRUE(w.tracks.empty());
  EXPECT_EQ(router.summary().malformed, 0u);
}

TEST(IngestRouterLimits, AForgedClockOffsetNeitherUnconfirmsNorMovesARobot) {
  Capture c;
  IngestRouter router(Layout(), {}, {}, c.Sinks());
  const int64_t offset = 2'000'000;  // the node's clock 2 ms behind
  auto truth_x = [](int64_t t) { return 0.5 + 0.3 * (t - kT0) * 1e-9; };
  int forged = 0, confirmed_ticks = 0, ticks = 0;
  double worst = 0;
  for (int i = 0; i < 300; ++i) {  // 10 s at 30 Hz
    const int64_t t = kT0 + i * kFrame;
    if (i % 30 == 0) router.Handle(wire::kTopicStatus, Status("a", offset), t);
    if (i % 15 == 7) {
      // Forged statuses for zone a: -10 s (past --max-clock-offset) and -1 s (a jump).
      router.Handle(wire::kTopicStatus, Status("a", forged % 2 ? -1 * kS : -10 * kS), t + 1);
      ++forged;
    }
    router.Handle(wire::kTopicFrame, Frame("a", t - offset, {At(truth_x(t), 0.5)}), t + 5'000'000);
    const auto w = router.Tick(t + 6'000'000);
    if (i >= 3) {
      ++ticks;
      confirmed_ticks += w.tracks.at(0).state == messages::TrackState::kConfirmed;
      worst = std::max(worst, std::abs(TrackOf(router, "r1", t).x - truth_x(t)));
    }
  }
  EXPECT_EQ(Refused(router, "clock_offset"), static_cast<uint64_t>(forged));
  EXPECT_EQ(confirmed_ticks, ticks);
  EXPECT_LT(worst, 0.01);
  EXPECT_EQ(router.Tick(kT0 + 10 * kS).zones.at(0).clock_offset_ns, offset);
  EXPECT_EQ(Refused(router, "capture_time"), 0u);
}

TEST(IngestRouterLimits, RobotsOnlyBecomeTracksWhereTheirZoneSees) {
  Capture c;
  IngestRouter router(Floor(), {}, {}, c.Sinks());  // --view-margin 1 m
  for (int i = 0; i < 10; ++i) {
    const int64_t t = kT0 + i * kFrame;
    // r2 is in the field file but not on zone a's floor (its view: x 0..2.1 m, y 0..1.1 m, grown by 1 m).
    router.Handle(wire::kTopicFrame, Frame("a", t, {At(5, 5, 101)}, kTagsA), t + 1'000'000);
    // A zone that reported no floor tag claims r1.
    router.Handle(wire::kTopicFrame, Frame("c", t, {At(1, 0.5)}), t + 1'000'000);
  }
  auto w = router.Tick(kT0 + kS / 2);
  EXPECT_TRUE(w.tracks.empty());
  EXPECT_EQ(Refused(router, "outside_view"), 20u);
  EXPECT_EQ(router.summary().core.outside_view, 20u);
  // Within the margin of zone a's view, near its edge (x 2.5 m, y -0.35 m): a track.
  for (int i = 10; i < 15; ++i) {
    const int64_t t = kT0 + i * kFrame;
    router.Handle(wire::kTopicFrame, Frame("a", t, {At(2.5, -0.35, 101)}, {3}), t + 1'000'000);
  }
  w = router.Tick(kT0 + 15 * kFrame);
  ASSERT_EQ(w.tracks.size(), 1u);
  EXPECT_EQ(w.tracks[0].robot, "r2");
  EXPECT_EQ(w.tracks[0].state, messages::TrackState::kConfirmed);
  EXPECT_NEAR(w.tracks[0].x, 2.5, 0.01);
  EXPECT_EQ(Refused(router, "outside_view"), 20u);
}

// r1 drives along y = 0.5 m at 0.2 m/s from x = 1 m in zone a's view (2 mm seeded noise).
struct Drive {
  std::mt19937 rng{12};
  std::normal_distribution<double> noise{0, 0.002};
  static double X(int64_t t) { return 1.0 + 0.2 * (t - kT0) * 1e-9; }
  messages::Detection Seen(int64_t t) { return At(X(t) + noise(rng), 0.5 + noise(rng)); }
};

TEST(IngestRouterLimits, ASecondZoneCannotDragATrackAwayFromWhereItsPrimaryZoneSeesIt) {
  Capture c;
  IngestRouter router(Floor(), {}, {}, c.Sinks());
  Drive drive;
  double worst = 0;
  for (int i = 0; i < 180; ++i) {  // 6 s at 30 Hz
    const int64_t t = kT0 + i * kFrame;
    router.Handle(wire::kTopicFrame, Frame("a", t, {drive.Seen(t)}, kTagsA), t + 4'000'000);
    if (t >= kT0 + kS) {
      // From 1 s on a forger claiming to be zone b (with a's floor tags, so its view covers the
      // robot) follows the robot and drifts away at 0.5 m/s.
      const double away = 0.5 * (t - kT0 - kS) * 1e-9;
      router.Handle(wire::kTopicFrame, Frame("b", t + 1'000'000, {At(Drive::X(t) + away, 0.5 + away)}, kTagsA), t + 5'000'000);
    }
    const auto track = TrackOf(router, "r1", t);
    worst = std::max(worst, std::hypot(track.x - Drive::X(t), track.y - 0.5));
  }
  EXPECT_LT(worst, 0.06) << "dragged " << worst << " m";
  std::printf("a forger drifting at 0.5 m/s dragged the track at most %.1f mm\n", worst * 1e3);
  // Refused while near (zone_conflict), then beyond the view's margin (outside_view).
  EXPECT_GT(Refused(router, "zone_conflict"), 20u);
  EXPECT_GT(Refused(router, "zone_conflict") + Refused(router, "outside_view"), 140u);
  const auto w = router.Tick(kT0 + 6 * kS);
  EXPECT_EQ(w.tracks.at(0).state, messages::TrackState::kConfirmed);
  EXPECT_EQ(w.tracks.at(0).zones, std::vector<std::string>{"a"});
}

TEST(IngestRouterLimits, ARealHandOverBetweenOverlappingZonesIsNoConflict) {
  Capture c;
  IngestRouter router(Floor(), {}, {}, c.Sinks());
  Drive drive;
  double worst = 0;
  for (int i = 0; i < 300; ++i) {  // 10 s: x 1 -> 3 m, through the overlap (x 1.6 .. 2.6 m)
    const int64_t t = kT0 + i * kFrame;
    const double x = Drive::X(t);
    if (x < 2.6) router.Handle(wire::kTopicFrame, Frame("a", t, {drive.Seen(t)}, kTagsA), t + 4'000'000);
    if (x > 1.6) {
      messages::Detection d = drive.Seen(t);
      d.x += 0.01;  // zone b's calibration 1 cm off zone a's
      router.Handle(wire::kTopicFrame, Frame("b", t + 2'000'000, {d}, kTagsB), t + 6'000'000);
    }
    worst = std::max(worst, std::hypot(TrackOf(router, "r1", t).x - x, TrackOf(router, "r1", t).y - 0.5));
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_EQ(Refused(router, "zone_conflict"), 0u);
  EXPECT_EQ(Refused(router, "outside_view"), 0u);
  EXPECT_EQ(router.summary().core.handovers, 1u);
}

}  // namespace
}  // namespace birdseye::aggregator
