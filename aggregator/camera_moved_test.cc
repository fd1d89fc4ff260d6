// The aggregator's camera-moved check, fed NodeStatus figures by hand: camera_moved after 2
// statuses past the threshold, the zone degraded and its measurements down-weighted until it
// settles (2 statuses under half the threshold, or a re-registration), exact.
#include <gtest/gtest.h>

#include "aggregator/aggregator.h"

namespace birdseye::aggregator {
namespace {

using messages::EventKind;

messages::NodeStatus Status(double floor_mm, uint32_t tags = 12, uint64_t reregistrations = 0) {
  messages::NodeStatus s;
  s.node_id = "zone3";
  s.calibration_id = "c0ffee";
  s.drift_mm = floor_mm / 2;
  s.drift_floor_mm = floor_mm;
  s.drift_px = floor_mm / 4;
  s.drift_tags = tags;
  s.reregistrations = reregistrations;
  return s;
}

// Feeds one status at t seconds and ticks right after: the events of both.
std::vector<messages::Event> Step(Aggregator* agg, const messages::NodeStatus& s, int t, messages::ZoneHealth* health = nullptr) {
  const int64_t t_ns = t * 1'000'000'000LL;
  std::vector<messages::Event> events = agg->FeedStatus(s, t_ns);
  const auto w = agg->Tick(t_ns + 1000, &events);
  std::erase_if(events, [](const messages::Event& e) { return e.kind == EventKind::kZoneStale; });
  if (health) {
    EXPECT_EQ(w.zones.size(), 1u);
    if (!w.zones.empty()) *health = w.zones[0];
  }
  return events;
}

TEST(CameraMoved, RaisedOnTwoStatusesPastTheThresholdThenSettled) {
  Aggregator agg({}, {});
  messages::ZoneHealth h;
  EXPECT_TRUE(Step(&agg, Status(2.9), 1, &h).empty());
  EXPECT_FALSE(h.degraded);
  EXPECT_EQ(h.drift_floor_mm, 2.9);
  EXPECT_EQ(h.drift_mm, 1.45);
  EXPECT_EQ(h.drift_px, 0.725);
  EXPECT_TRUE(Step(&agg, Status(3.5), 2).empty());   // one past: not yet
  EXPECT_TRUE(Step(&agg, Status(2.0), 3).empty());   // the run is broken
  EXPECT_TRUE(Step(&agg, Status(3.5), 4).empty());
  const auto moved = Step(&agg, Status(3.6), 5, &h);
  ASSERT_EQ(moved.size(), 1u);
  EXPECT_EQ(moved[0].kind, EventKind::kCameraMoved);
  EXPECT_EQ(moved[0].subject, "zone3");
  EXPECT_EQ(moved[0].value, 3.6);
  EXPECT_EQ(moved[0].t_ns, 5'000'000'000LL);  // the status's receive time
  EXPECT_EQ(moved[0].detail,
            "floor drift 3.60 mm (threshold 3 mm), camera centre 1.80 mm, floor tags 0.90 px over 12 tags; its measurements weigh 1/25");
  EXPECT_TRUE(h.degraded);
  EXPECT_EQ(h.drift_floor_mm, 3.6);
  // Raised once; between half the threshold and the threshold it stays degraded.
  EXPECT_TRUE(Step(&agg, Status(4.0), 6).empty());
  EXPECT_TRUE(Step(&agg, Status(2.0), 7).empty());
  EXPECT_TRUE(Step(&agg, Status(1.4), 8, &h).empty());
  EXPECT_TRUE(h.degraded);
  const auto settled = Step(&agg, Status(1.2), 9, &h);
  ASSERT_EQ(settled.size(), 1u);
  EXPECT_EQ(settled[0].kind, EventKind::kCameraSettled);
  EXPECT_EQ(settled[0].value, 1.2);
  EXPECT_FALSE(h.degraded);
}

TEST(CameraMoved, UnmeasuredStatusesNeverRaiseItAndBreakTheRun) {
  Aggregator agg({}, {});
  EXPECT_TRUE(Step(&agg, Status(50, 0), 1).empty());
  EXPECT_TRUE(Step(&agg, Status(50, 0), 2).empty());
  EXPECT_TRUE(Step(&agg, Status(5), 3).empty());
  EXPECT_TRUE(Step(&agg, Status(50, 0), 4).empty());
  EXPECT_TRUE(Step(&agg, Status(5), 5).empty());
  EXPECT_EQ(Step(&agg, Status(5), 6).size(), 1u);
}

TEST(CameraMoved, AThresholdOfTheOptions) {
  AggregatorOptions o;
  o.moved_threshold_mm = 10;
  Aggregator agg({}, o);
  EXPECT_TRUE(Step(&agg, Status(9), 1).empty());
  EXPECT_TRUE(Step(&agg, Status(9), 2).empty());
  EXPECT_TRUE(Step(&agg, Status(11), 3).empty());
  EXPECT_EQ(Step(&agg, Status(11), 4).size(), 1u);
  std::string why;
  o.moved_threshold_mm = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--moved-threshold", 0), 0u) << why;
  o = {};
  o.degraded_weight = 0.5;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--degraded-weight", 0), 0u) << why;
}

TEST(CameraMoved, AReregistrationSettlesIt) {
  Aggregator agg({}, {});
  // A node already re-registered before this aggregator started: no event for that.
  EXPECT_TRUE(Step(&agg, Status(0.2, 12, 4), 1).empty());
  Step(&agg, Status(6.5, 12, 4), 2);
  ASSERT_EQ(Step(&agg, Status(6.5, 12, 4), 3).size(), 1u);
  messages::ZoneHealth h;
  const auto events = Step(&agg, Status(0, 0, 5), 4, &h);  // adopted: no drift figure yet
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, EventKind::kCameraReregistered);
  EXPECT_EQ(events[0].value, 6.5);  // the drift it corrected
  EXPECT_EQ(events[1].kind, EventKind::kCameraSettled);
  EXPECT_EQ(events[1].detail, "re-registered (calibration c0ffee)");
  EXPECT_FALSE(h.degraded);
  // A re-registration of an undegraded zone is reported, nothing settles.
  const auto again = Step(&agg, Status(0.1, 12, 6), 5);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].kind, EventKind::kCameraReregistered);
}

TEST(CameraMoved, ADegradedZonesMeasurementsWeighLess) {
  field::FieldLayout layout;
  layout.robots.push_back({"r1", 100, 0.1, 0.12, 0, 0.09});
  messages::ZoneFrame f;
  f.node_id = "zone3";
  f.t_capture_ns = 10'000'000'000LL;
  messages::Detection d;
  d.tag = 100;
  d.x = 1;
  d.y = 2;
  d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
  d.yaw_var = 1e-4;
  f.detections.push_back(d);
  for (const bool degraded : {false, true}) {
    Aggregator agg(layout, {});
    if (degraded) {
      Step(&agg, Status(5), 1);
      Step(&agg, Status(5), 2);
    }
    agg.Feed(f, f.t_capture_ns);
    messages::Track t;
    ASSERT_TRUE(agg.TrackAt("r1", f.t_capture_ns, &t));
    // The first measurement is the track's covariance: its variance, or 25 times it.
    EXPECT_EQ(t.cov_xy(0, 0), (degraded ? 25.0 : 1.0) * 1e-6);
    EXPECT_EQ(t.yaw_var, (degraded ? 25.0 : 1.0) * 1e-4);
  }
}

}  // namespace
}  // namespace birdseye::aggregator
