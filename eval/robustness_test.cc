#include "eval/robustness.h"

#include <gtest/gtest.h>

#include "eval/static_eval.h"

namespace birdseye::eval {
namespace {

// 100 frames at 10 Hz in zone1: tag 100 in 90 of them, tag 201 falsely in 2.
FrameLog StaticLog() {
  FrameLog log;
  for (int i = 0; i < 100; ++i) {
    const double t = i * 0.1;
    log.frames["zone1"].push_back(t);
    log.frames["zone2"].push_back(t + 0.05);
    if (i % 10 != 3) log.sightings.push_back({t, "zone1", uint64_t(i), 100, "r1", 1.0, 2.0, 0});
    if (i == 10 || i == 70) log.sightings.push_back({t + 0.05, "zone2", uint64_t(i), 201, "", 0, 0, 0});
  }
  return log;
}

TEST(Robustness, StaticAndRemovedRatesAreFramesShowingTheMarker) {
  const auto log = StaticLog();
  const auto s = EvaluateRobustness(Experiment::kStatic, {100}, log, {});
  ASSERT_EQ(s.markers.size(), 1u);
  EXPECT_EQ(s.markers[0].zone, "zone1");
  EXPECT_EQ(s.markers[0].frames, 100u);
  EXPECT_EQ(s.markers[0].detected, 90u);
  EXPECT_DOUBLE_EQ(s.markers[0].Rate(), 0.9);
  const auto r = EvaluateRobustness(Experiment::kRemoved, {200, 201}, log, {});
  EXPECT_EQ(r.markers[0].Rate(), 0.0);     // removed and never falsely seen
  EXPECT_DOUBLE_EQ(r.markers[1].Rate(), 0.02);
  EXPECT_EQ(r.markers[1].zone, "zone2");
  EXPECT_DOUBLE_EQ(r.MeanRate(), 0.01);
  const auto md = RobustnessMarkdown({s, r});
  EXPECT_NE(md.find("| static | 200 | 90.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| removed | 200 | - | 0.0 | 2.0 | 1.0 |"), std::string::npos) << md;
}

TEST(Robustness, DynamicCountsFramesWithinVisits) {
  FrameLog log;
  for (int i = 0; i < 100; ++i) log.frames["zone1"].push_back(i * 0.1);
  // Visit 1: frames 10..29 with 5 misses; visit 2 (after a 3 s gap): frames 60..69, no miss.
  for (int i = 10; i < 30; ++i) {
    if (i % 4 != 1) log.sightings.push_back({i * 0.1, "zone1", uint64_t(i), 100, "r1", 0, 0, 0});
  }
  for (int i = 60; i < 70; ++i) log.sightings.push_back({i * 0.1, "zone1", uint64_t(i), 100, "r1", 0, 0, 0});
  const auto d = EvaluateRobustness(Experiment::kDynamic, {100}, log, {});
  // Visit 1 spans frames 10..28 (19 frames; 29 % 4 == 1 is a miss at its end), 15 detected.
  EXPECT_EQ(d.markers[0].frames, 19u + 10u);
  EXPECT_EQ(d.markers[0].detected, 15u + 10u);
}

TEST(Static, PerAxisMeanStdAndGroups) {
  FrameLog log;
  // Position A (tag 1) sampled at x = 1.000 +- 0.001 alternately, y = 2.003: error y 3 mm.
  for (int i = 0; i < 10; ++i) {
    log.sightings.push_back({i * 0.1, i < 5 ? "zone1" : "zone2", uint64_t(i), 1, "", 1.0 + (i % 2 ? 0.001 : -0.001), 2.003, 0});
  }
  // Position B (tag 2) exact.
  for (int i = 0; i < 4; ++i) log.sightings.push_back({i * 0.1, "zone2", uint64_t(i), 2, "", 3.0, 4.0, 0});
  std::vector<SurveyedPosition> pos = {{"A", 1, 1.0, 2.0, "central"}, {"B", 2, 3.0, 4.0, "dispersed"}, {"C", 3, 0, 0, "dispersed"}};
  const auto r = EvaluateStatic(pos, log, {});
  ASSERT_EQ(r.positions.size(), 3u);
  EXPECT_EQ(r.positions[0].samples, 10u);
  EXPECT_NEAR(r.positions[0].x.mean, 1.0, 1e-12);
  EXPECT_NEAR(r.positions[0].x.std, 0.001 * std::sqrt(10.0 / 9.0), 1e-12);  // sample std
  EXPECT_NEAR(r.positions[0].error_y, 0.003, 1e-12);
  EXPECT_NEAR(r.positions[1].error, 0, 1e-12);
  EXPECT_EQ(r.missing, 1u);
  EXPECT_EQ(r.groups[0].name, "all");
  EXPECT_EQ(r.groups[0].positions, 2u);
  EXPECT_NEAR(r.groups[0].error_y, 0.0015, 1e-12);
  EXPECT_NEAR(r.groups[1].error_y, 0.003, 1e-12);  // central: A only
  ASSERT_EQ(r.zones.size(), 2u);                   // zone1 saw A; zone2 saw A and B
  EXPECT_EQ(r.zones[1].positions, 2u);
  // --samples 4 keeps the first four samples of A only.
  StaticOptions o;
  o.samples = 4;
  EXPECT_EQ(EvaluateStatic(pos, log, o).positions[0].samples, 4u);
}

}  // namespace
}  // namespace birdseye::eval
