#include "aggregator/field_events.h"

#include <cmath>
#include <map>
#include <memory>
#include <tuple>
#include <set>

#include <gtest/gtest.h>

namespace birdseye::aggregator {
namespace {

field::FieldLayout Layout() {
  field::FieldLayout f;
  f.robots = {{"r1", 100, 0.1, 0.1, 0, 0.10}, {"r2", 101, 0.1, 0.1, 0, 0.15}, {"r3", 102, 0.1, 0.1, 0, 0}};
  f.regions = {{"parking", {{1, 1}, {2, 1}, {2, 2}, {1, 2}}}};
  f.lines = {{"finish", {3, 0}, {3, 4}}};
  return f;
}

constexpr int64_t kS = 1'000'000'000;

std::vector<messages::Event> Kinds(const std::vector<messages::Event>& in, messages::EventKind kind) {
  std::vector<messages::Event> out;
  for (const auto& e : in) {
    if (e.kind == kind) out.push_back(e);
  }
  return out;
}

TEST(FieldEvents, RegionEnterLeaveWithTheTimeSpent) {
  FieldEvents ev(Layout());
  // r1 drives along y = 1.5 at 0.5 m/s from x = 0, one pose every 0.1 s: enters at x = 1 (t = 2 s)
  // and leaves after x = 2 (t = 4.1 s, the first pose outside).
  std::vector<messages::Event> all;
  for (int k = 0; k <= 60; ++k) {
    auto e = ev.Observe("r1", k * kS / 10, 0.05 * k + 0.001, 1.5);
    all.insert(all.end(), e.begin(), e.end());
  }
  const auto enter = Kinds(all, messages::EventKind::kRegionEnter), leave = Kinds(all, messages::EventKind::kRegionLeave);
  ASSERT_EQ(enter.size(), 1u);
  ASSERT_EQ(leave.size(), 1u);
  EXPECT_EQ(enter[0].t_ns, 2 * kS);
  EXPECT_EQ(enter[0].other, "parking");
  EXPECT_EQ(leave[0].t_ns, 4 * kS);
  EXPECT_NEAR(leave[0].value, 2.0, 1e-9);
  EXPECT_NEAR(ev.TimeInRegion("r1", "parking", 10 * kS), 2.0, 1e-9);
}

TEST(FieldEvents, LineCrossingTimeIsInterpolatedAndDirectionGiven) {
  FieldEvents ev(Layout());
  EXPECT_TRUE(ev.Observe("r3", 0, 2.5, 1).empty());
  // From x = 2.5 to 3.5 in 1 s: crosses x = 3 at 0.5 s, moving right: the line runs up (+y), so
  // the robot goes from its left to its right.
  auto e = Kinds(ev.Observe("r3", kS, 3.5, 1), messages::EventKind::kLineCross);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].t_ns, kS / 2);
  EXPECT_EQ(e[0].other, "finish");
  EXPECT_NE(e[0].detail.find("left to right"), std::string::npos);
  e = Kinds(ev.Observe("r3", 2 * kS, 2.9, 1), messages::EventKind::kLineCross);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NE(e[0].detail.find("right to left"), std::string::npos);
  // A step past the gap limit is not a step.
  EXPECT_TRUE(Kinds(ev.Observe("r3", 10 * kS, 3.5, 1), messages::EventKind::kLineCross).empty());
  // Ending exactly on the line and leaving it again makes one crossing (on the line counts as
  // left, so the second step is the crossing).
  FieldEvents ev2(Layout());
  ev2.Observe("r3", 0, 2.5, 1);
  size_t n = Kinds(ev2.Observe("r3", kS, 3.0, 1), messages::EventKind::kLineCross).size();
  n += Kinds(ev2.Observe("r3", 2 * kS, 3.5, 1), messages::EventKind::kLineCross).size();
  EXPECT_EQ(n, 1u);
}

TEST(FieldEvents, FootprintsTouchAtTheSumOfRadii) {
  FieldEvents ev(Layout());
  ev.Observe("r2", 0, 1.0, 0);
  // r1 approaches r2: radii 0.10 + 0.15 = 0.25 m.
  EXPECT_TRUE(Kinds(ev.Observe("r1", kS / 10, 0.70, 0), messages::EventKind::kContact).empty());  // 0.30 apart
  auto c = Kinds(ev.Observe("r1", 2 * kS / 10, 0.76, 0), messages::EventKind::kContact);           // 0.24 apart
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].other, "r2");
  EXPECT_NEAR(c[0].value, 0.24, 1e-12);
  // Hysteresis: 0.253 apart is still in contact, 0.26 ends it.
  EXPECT_TRUE(Kinds(ev.Observe("r1", 3 * kS / 10, 0.747, 0), messages::EventKind::kContactEnd).empty());
  EXPECT_EQ(Kinds(ev.Observe("r1", 4 * kS / 10, 0.74, 0), messages::EventKind::kContactEnd).size(), 1u);
  // r3 has no radius: never in contact.
  EXPECT_TRUE(Kinds(ev.Observe("r3", 5 * kS / 10, 1.0, 0), messages::EventKind::kContact).empty());
  // Touching again, then r1 jumps far away (out of the neighbouring grid cells): the contact ends.
  ASSERT_EQ(Kinds(ev.Observe("r1", 5 * kS / 10, 0.8, 0), messages::EventKind::kContact).size(), 1u);
  EXPECT_EQ(Kinds(ev.Observe("r1", 6 * kS / 10, 5.0, 3.0), messages::EventKind::kContactEnd).size(), 1u);
  // A stale pose of r2 (over 0.5 s old) does not make contact.
  EXPECT_TRUE(Kinds(ev.Observe("r1", 20 * kS / 10, 0.9, 0), messages::EventKind::kContact).empty());
}

TEST(FieldEvents, TheContactGridFindsWhatCheckingEveryPairFinds) {
  // 40 robots wandering in 3 x 3 m; a brute-force reference applies the same rules to every pair.
  field::FieldLayout f;
  for (int i = 0; i < 40; ++i) f.robots.push_back({"r" + std::to_string(i), 100 + i, 0.1, 0.1, 0, 0.05 + 0.002 * i});
  FieldEvents ev(f);
  std::map<std::string, std::pair<Eigen::Vector2d, int64_t>> pose;
  std::set<std::pair<std::string, std::string>> reference, found;
  uint32_t seed = 12345;
  auto rnd = [&]() { return (seed = seed * 1664525u + 1013904223u) / 4294967296.0; };
  std::vector<Eigen::Vector2d> at(40);
  for (auto& p : at) p = {3 * rnd(), 3 * rnd()};
  int contacts = 0;
  for (int step = 0; step < 400; ++step) {
    const int i = step % 40;
    at[i] += Eigen::Vector2d(rnd() - 0.5, rnd() - 0.5) * 0.3;
    const int64_t t = step * kS / 100;
    const std::string me = f.robots[i].name;
    for (const auto& e : ev.Observe(me, t, at[i].x(), at[i].y())) {
      const auto key = std::minmax(e.subject, e.other);
      if (e.kind == messages::EventKind::kContact) found.insert(key), ++contacts;
      if (e.kind == messages::EventKind::kContactEnd) found.erase(key);
    }
    pose[me] = {at[i], t};
    for (const auto& [name, q] : pose) {
      if (name == me) continue;
      const int j = std::stoi(name.substr(1));
      const double d = (q.first - at[i]).norm(), touch = f.robots[i].radius + f.robots[j].radius;
      const bool fresh = std::abs(t - q.second) * 1e-9 <= 0.5;
      const auto key = std::minmax(me, name);
      const bool was = reference.count(key) > 0;
      if (!was && fresh && d <= touch) reference.insert(key);
      if (was && (!fresh || d > touch + 0.005)) reference.erase(key);
    }
    ASSERT_EQ(found, reference) << "step " << step;
  }
  EXPECT_GT(contacts, 5) << "the walk makes contacts to compare";
}

}  // namespace
}  // namespace birdseye::aggregator

namespace birdseye::aggregator {
namespace {

// Every field of each event, for exact comparison.
std::vector<std::string> Describe(const std::vector<messages::Event>& events) {
  std::vector<std::string> out;
  for (const auto& e : events) {
    out.push_back(std::to_string(e.t_ns) + " " + messages::ToString(e.kind) + " " + e.subject + " " + e.other + " " + e.detail + " " +
                  std::to_string(e.value));
  }
  return out;
}

// r1 swings past r2 (contacts, in and out of the parking), r3 crosses the finish at step 25.
std::vector<messages::Event> Step(FieldEvents* ev, int k) {
  const int64_t t = k * kS / 20;
  std::vector<messages::Event> all;
  for (const auto& [robot, x, y] : std::vector<std::tuple<std::string, double, double>>{
           {"r1", 1.6 + 0.5 * std::sin(0.3 * k), 1.5}, {"r2", 1.6, 1.5 + 0.002 * k}, {"r3", 3.5 - 0.02 * k, 1.0}}) {
    auto e = ev->Observe(robot, t, x, y);
    all.insert(all.end(), e.begin(), e.end());
  }
  return all;
}

// Copies and moves carry their own state: the old grid of pointers into the source's robot map
// made a copy read freed memory once the source was gone (AddressSanitizer:
// heap-use-after-free), and a moved-from source's changes leak into the copy.
TEST(FieldEvents, ACopyOrAMoveOutlivesItsSourceAndMatchesAnUntouchedInstance) {
  FieldEvents reference(Layout());
  auto source = std::make_unique<FieldEvents>(Layout());
  std::vector<std::string> expected, got;
  for (int k = 0; k < 20; ++k) {
    const auto a = Describe(Step(&reference, k)), b = Describe(Step(source.get(), k));
    ASSERT_EQ(a, b);
  }
  FieldEvents copy = *source;
  FieldEvents moved = std::move(*std::make_unique<FieldEvents>(*source));  // a move from a temporary copy
  // The source goes on with other poses, then goes away; another instance takes its memory.
  for (int k = 20; k < 30; ++k) source->Observe("r1", k * kS / 20, 9, 9);
  source.reset();
  auto filler = std::make_unique<FieldEvents>(Layout());
  for (int k = 0; k < 30; ++k) filler->Observe("r2", k * kS / 20, 1.0, 1.5);
  for (int k = 20; k < 60; ++k) {
    const auto want = Describe(Step(&reference, k));
    expected.insert(expected.end(), want.begin(), want.end());
    const auto c = Describe(Step(&copy, k));
    got.insert(got.end(), c.begin(), c.end());
    EXPECT_EQ(Describe(Step(&moved, k)), want) << k;
  }
  EXPECT_EQ(got, expected);
  size_t contacts = 0;
  for (const auto& e : expected) contacts += e.find(" contact ") != std::string::npos;
  EXPECT_GE(contacts, 2u) << "the path makes contacts after the copy";
  EXPECT_NEAR(copy.TimeInRegion("r1", "parking", 3 * kS), reference.TimeInRegion("r1", "parking", 3 * kS), 1e-12);
}

}  // namespace
}  // namespace birdseye::aggregator
