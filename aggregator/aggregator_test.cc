#include "aggregator/aggregator.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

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
    const int64_t t = i * int64_t{33'333'333};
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
  ASSERT_TRUE(agg.TrackAt("r1", 60 * int64_t{33'333'333}, &t));
  EXPECT_EQ(t.zones, std::vector<std::string>{"b"});
  EXPECT_EQ(t.state, messages::TrackState::kConfirmed);
  EXPECT_NEAR(t.vx, 1.0, 0.05);
}

TEST(Aggregator, ALateFramesInstantGetsTheStateOfThatInstant) {
  // r1 at 1 m/s along x, 30 Hz from zone a; frame 45 arrives after frame 50.
  Aggregator agg(Layout(), {});
  auto feed = [&](int i) {
    const int64_t t = i * int64_t{33'333'333};
    agg.Feed(Frame("a", t, {{100, i / 30.0, 0.5}}), t + 5'000'000);
  };
  for (int i = 0; i <= 50; ++i) {
    if (i != 45) feed(i);
  }
  feed(45);
  EXPECT_EQ(agg.stats().too_late, 0u);
  messages::Track t;
  ASSERT_TRUE(agg.TrackAt("r1", 45 * int64_t{33'333'333}, &t));
  EXPECT_NEAR(t.x, 1.5, 0.005);  // not the newest, 50/30 = 1.67 m
  ASSERT_TRUE(agg.TrackAt("r1", 50 * int64_t{33'333'333}, &t));
  EXPECT_NEAR(t.x, 50 / 30.0, 0.005);
  // Past the tracker's reorder window (0.5 s): no state for that instant.
  EXPECT_FALSE(agg.TrackAt("r1", 20 * int64_t{33'333'333}, &t));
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

TEST(Aggregator, EachDetectionOfAFrameIsFusedAtItsOwnInstant) {
  // A rolling shutter: on every frame r1 (near the top rows) was seen 5 ms after the frame's
  // time, r2 (lower) 25 ms after; both drive along x at 2 m/s. The node's clock is 1 s behind.
  Aggregator agg(Layout(), {});
  agg.SetClockOffset("a", 1'000'000'000);
  const int64_t offset = 1'000'000'000, own1 = 5'000'000, own2 = 25'000'000;
  auto x_at = [](int64_t t_node_ns) { return 0.5 + 2.0 * t_node_ns * 1e-9; };
  int64_t t = 0;
  for (int i = 0; i < 30; ++i) {
    t = i * 33'333'333;
    messages::ZoneFrame f = Frame("a", t, {{100, x_at(t + own1), 0.5}, {101, x_at(t + own2), 1.5}});
    f.detections[0].t_capture_ns = t + own1;
    f.detections[1].t_capture_ns = t + own2;
    agg.Feed(f, t + offset + 40'000'000);
  }
  messages::Track r1, r2;
  ASSERT_TRUE(agg.TrackAt("r1", t + offset + own1, &r1));
  ASSERT_TRUE(agg.TrackAt("r2", t + offset + own2, &r2));
  EXPECT_EQ(r1.last_seen_ns, t + offset + own1);  // each at its own instant, on the aggregator clock
  EXPECT_EQ(r2.last_seen_ns, t + offset + own2);
  EXPECT_NEAR(r1.x, x_at(t + own1), 0.5e-3);
  EXPECT_NEAR(r2.x, x_at(t + own2), 0.5e-3);
  EXPECT_NEAR(r2.vx, 2.0, 0.01);
  // At the frame's instant both are where they were then (fused at the frame's time, r2 would
  // be 2 m/s x 25 ms = 50 mm ahead).
  ASSERT_TRUE(agg.TrackAt("r2", t + offset, &r2));
  EXPECT_NEAR(r2.x, x_at(t), 0.5e-3);
  // A detection without its own instant (0) is fused at the frame's time, as before.
  const int64_t next = t + 33'333'333;
  agg.Feed(Frame("a", next, {{100, x_at(next), 0.5}}), next + offset + 40'000'000);
  ASSERT_TRUE(agg.TrackAt("r1", next + offset, &r1));
  EXPECT_EQ(r1.last_seen_ns, next + offset);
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
    const int64_t t = i * int64_t{33'333'333};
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

namespace birdseye::aggregator {
namespace {

// Everything a step of the fixed scenario produces, as text for exact comparison.
std::vector<std::string> DriveStep(Aggregator* agg, int i) {
  const int64_t t = i * int64_t{33'333'333};
  std::vector<messages::Event> events;
  // r1 along x from zone a into zone b (hand-over) and through the parking; r2 swings by r1.
  const double x1 = i / 30.0, x2 = x1 + 0.3 * std::sin(0.2 * i);
  for (const char* zone : {"a", "b"}) {
    const bool sees = zone[0] == 'a' ? x1 < 1.2 : x1 > 0.8;
    if (!sees) continue;
    auto e = agg->Feed(Frame(zone, t, {{100, x1, 0.5}, {101, x2, 0.6}}), t + 5'000'000);
    events.insert(events.end(), e.begin(), e.end());
  }
  const auto w = agg->Tick(t + 6'000'000, &events);
  std::vector<std::string> out;
  for (const auto& e : events) out.push_back(std::to_string(e.t_ns) + " " + messages::ToString(e.kind) + " " + e.subject + " " + e.detail);
  for (const auto& tr : w.tracks) {
    char line[300];
    std::snprintf(line, sizeof(line), "%s %d %.17g %.17g %.17g %.17g %d", tr.robot.c_str(), tr.tag, tr.x, tr.y, tr.vx, tr.cov_xy(0, 0),
                  static_cast<int>(tr.state));
    out.push_back(line);
    for (const auto& z : tr.zones) out.back() += " " + z;
  }
  return out;
}

field::FieldLayout EventLayout() {
  auto layout = Layout();
  layout.regions = {{"parking", {{1, 0}, {2, 0}, {2, 1}, {1, 1}}}};
  layout.lines = {{"finish", {1.5, -1}, {1.5, 2}}};
  return layout;
}

// Copies and moves carry their own state. With tracks that pointed at the source's layout
// (and field events that pointed into their own robot map) a copy read the source's memory:
// freed once the source was destroyed (AddressSanitizer: heap-use-after-free), overwritten here
// by another aggregator with other robot names.
TEST(Aggregator, ACopyOrAMoveOutlivesItsSourceAndMatchesAnUntouchedInstance) {
  Aggregator reference(EventLayout(), {});
  auto source = std::make_unique<Aggregator>(EventLayout(), AggregatorOptions{});
  for (int i = 0; i < 20; ++i) ASSERT_EQ(DriveStep(&reference, i), DriveStep(source.get(), i));
  Aggregator copy = *source;
  Aggregator moved = std::move(*std::make_unique<Aggregator>(*source));
  for (int i = 20; i < 25; ++i) source->Feed(Frame("a", i * int64_t{33'333'333}, {{100, 5, 5}}), i * int64_t{33'333'333});
  source.reset();
  field::FieldLayout other;
  for (int r = 0; r < 8; ++r) other.robots.push_back({"zz" + std::to_string(r), 100 + r, 0.1, 0.1, 0, 0.2});
  auto filler = std::make_unique<Aggregator>(other, AggregatorOptions{});
  for (int i = 0; i < 5; ++i) filler->Feed(Frame("q", i, {{100, 9, 9}, {101, 8, 8}}), i);
  std::vector<std::string> expected, got;
  for (int i = 20; i < 70; ++i) {
    const auto want = DriveStep(&reference, i);
    expected.insert(expected.end(), want.begin(), want.end());
    const auto c = DriveStep(&copy, i);
    got.insert(got.end(), c.begin(), c.end());
    EXPECT_EQ(DriveStep(&moved, i), want) << i;
  }
  EXPECT_EQ(got, expected);
  // The scenario does exercise hand-over and field events after the copy.
  EXPECT_GE(copy.stats().handovers, 1u);
  EXPECT_EQ(copy.stats().handovers, reference.stats().handovers);
  EXPECT_GT(copy.stats().field_events, 2u);
  EXPECT_EQ(copy.stats().field_events, reference.stats().field_events);
}

}  // namespace
}  // namespace birdseye::aggregator
