#include "aggregator/aggregator.h"

#include <map>

#include <gtest/gtest.h>

namespace birdseye::aggregator {
namespace {

field::FieldLayout Layout() {
  field::FieldLayout f;
  f.robots.push_back({"r1", 100, 0.1, 0.12, 0, 0.09});
  f.robots.push_back({"r2", 101, 0.1, 0.08, 0, 0.09});
  return f;
}

messages::ZoneFrame Frame(const std::string& node, int64_t t_ns, std::vector<std::tuple<int, double, double>> robots) {
  messages::ZoneFrame f;
  f.node_id = node;
  f.t_capture_ns = t_ns;
  for (const auto& [tag, x, y] : robots) {
    messages::Detection d;
    d.tag = tag;
    d.x = x;
    d.y = y;
    d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
    d.yaw_var = 1e-4;
    f.detections.push_back(d);
  }
  return f;
}

TEST(Aggregator, OneTrackPerRobotAcrossAHandOver) {
  Aggregator agg(Layout(), {});
  // r1 drives along x at 1 m/s from zone a (x < 1.2) to zone b (x > 0.8); both see 0.8..1.2.
  int handover_events = 0;
  for (int i = 0; i <= 60; ++i) {
    const int64_t t = i * 33'333'333;
    const double x = 0.0 + i / 30.0;
    for (const char* zone : {"a", "b"}) {
      const bool sees = zone[0] == 'a' ? x < 1.2 : x > 0.8;
      if (!sees) continue;
      for (const auto& e : agg.Feed(Frame(zone, t, {{100, x, 0.5}}), t + 5'000'000)) handover_events += e.kind == messages::EventKind::kHandover;
    }
    const auto w = agg.Tick(t + 6'000'000, nullptr);
    ASSERT_EQ(w.tracks.size(), 1u);
    EXPECT_EQ(w.tracks[0].robot, "r1");
    EXPECT_NEAR(w.tracks[0].x, x, 0.01);
  }
  EXPECT_EQ(agg.stats().handovers, 1u);
  EXPECT_EQ(handover_events, 1);
  messages::Track t;
  ASSERT_TRUE(agg.TrackAt("r1", 60 * 33'333'333, &t));
  EXPECT_EQ(t.zones, std::vector<std::string>{"b"});
  EXPECT_EQ(t.state, messages::TrackState::kConfirmed);
  EXPECT_NEAR(t.vx, 1.0, 0.05);
}

TEST(Aggregator, ZonesGoStaleAfterTwoSecondsAndComeBack) {
  Aggregator agg(Layout(), {});
  agg.Feed(Frame("a", 0, {}), 0);
  agg.Feed(Frame("b", 0, {}), 0);
  std::vector<messages::Event> events;
  for (int64_t t = 0; t <= 2'500'000'000; t += 100'000'000) {
    agg.Feed(Frame("a", t, {}), t);  // only a keeps sending
    auto w = agg.Tick(t, &events);
    for (const auto& z : w.zones) {
      if (z.node_id == "b") EXPECT_EQ(z.stale, t > 2'000'000'000) << t;
      if (z.node_id == "a") EXPECT_FALSE(z.stale);
    }
  }
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, messages::EventKind::kZoneStale);
  EXPECT_EQ(events[0].subject, "b");
  agg.Feed(Frame("b", 2'600'000'000, {}), 2'600'000'000);
  events.clear();
  agg.Tick(2'600'000'000, &events);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, messages::EventKind::kZoneBack);
}

TEST(Aggregator, TracksCoastThenAreLost) {
  Aggregator agg(Layout(), {});
  for (int i = 0; i < 5; ++i) agg.Feed(Frame("a", i * 33'000'000, {{101, 1, 1}}), i * 33'000'000);
  std::vector<messages::Event> events;
  EXPECT_EQ(agg.Tick(200'000'000, &events).tracks[0].state, messages::TrackState::kConfirmed);
  EXPECT_EQ(agg.Tick(600'000'000, &events).tracks[0].state, messages::TrackState::kCoasting);
  EXPECT_EQ(agg.Tick(2'500'000'000, &events).tracks[0].state, messages::TrackState::kLost);
  agg.Tick(2'600'000'000, &events);
  ASSERT_EQ(std::count_if(events.begin(), events.end(), [](const auto& e) { return e.kind == messages::EventKind::kTrackLost; }), 1);
}

TEST(Aggregator, ClockOffsetMovesCaptureTimesAndUnknownTagsAreCounted) {
  Aggregator agg(Layout(), {});
  agg.SetClockOffset("a", 1'000'000'000);  // the node's clock is 1 s behind
  agg.Feed(Frame("a", 0, {{100, 1, 1}, {555, 2, 2}}), 1'000'000'000);
  messages::Track t;
  ASSERT_TRUE(agg.TrackAt("r1", 1'000'000'000, &t));
  EXPECT_EQ(t.last_seen_ns, 1'000'000'000);
  EXPECT_EQ(agg.stats().unknown_robot, 1u);
  EXPECT_EQ(agg.stats().detections, 2u);
}

}  // namespace
}  // namespace birdseye::aggregator

namespace birdseye::aggregator {
namespace {

TEST(Aggregator, FieldEventsComeFromFusedPosesAtCaptureTime) {
  auto layout = Layout();
  layout.regions = {{"parking", {{1, -1}, {2, -1}, {2, 1}, {1, 1}}}};
  layout.lines = {{"finish", {2.5, -1}, {2.5, 1}}};
  Aggregator agg(layout, {});
  // r1 drives along x at 1 m/s through the parking (1..2 m) and over the finish (2.5 m) at 30 Hz.
  std::vector<messages::Event> all;
  for (int64_t i = 0; i <= 90; ++i) {
    const int64_t t = i * 33'333'333;
    auto e = agg.Feed(Frame("a", t, {{100, i / 30.0, 0.0}}), t + 1'000'000);
    all.insert(all.end(), e.begin(), e.end());
  }
  std::map<messages::EventKind, std::vector<messages::Event>> by_kind;
  for (const auto& e : all) by_kind[e.kind].push_back(e);
  ASSERT_EQ(by_kind[messages::EventKind::kRegionEnter].size(), 1u);
  ASSERT_EQ(by_kind[messages::EventKind::kRegionLeave].size(), 1u);
  ASSERT_EQ(by_kind[messages::EventKind::kLineCross].size(), 1u);
  // Entered at 1.0 m (t = 1 s, the first pose inside, within a frame), left after about 1 s.
  EXPECT_NEAR(by_kind[messages::EventKind::kRegionEnter][0].t_ns * 1e-9, 1.0, 0.034);
  EXPECT_NEAR(by_kind[messages::EventKind::kRegionLeave][0].value, 1.0, 0.034);
  EXPECT_NEAR(by_kind[messages::EventKind::kLineCross][0].t_ns * 1e-9, 2.5, 0.005);
  EXPECT_EQ(agg.stats().field_events, 3u);
}

}  // namespace
}  // namespace birdseye::aggregator
