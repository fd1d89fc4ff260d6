#include "demo/scoring.h"

#include <cmath>

#include <gtest/gtest.h>

namespace birdseye::demo {
namespace {

constexpr int64_t kStart = 1'700'000'000'000'000'000;  // the robots start driving, wall ns
constexpr double kSeconds = 10;                        // and drive this long

int64_t At(double tau_s) { return kStart + static_cast<int64_t>(std::llround(tau_s * 1e9)); }

// Two robots on straight lines: r1 along x at 0.5 m/s, r2 down y at 0.25 m/s.
std::vector<sim::RobotState> Truth(double tau) {
  return {{"r1", 1 + 0.5 * tau, 1.0, 0.2}, {"r2", 3.0, 2 - 0.25 * tau, -1.0}};
}

messages::Track TrackAt(const std::string& robot, double tau, double dx, double dy, double dyaw,
                        messages::TrackState state = messages::TrackState::kConfirmed) {
  for (const auto& r : Truth(tau)) {
    if (r.name != robot) continue;
    messages::Track t;
    t.robot = robot;
    t.x = r.x + dx;
    t.y = r.y + dy;
    t.yaw = r.yaw + dyaw;
    t.state = state;
    return t;
  }
  return {};
}

messages::WorldState State(double tau, std::vector<messages::Track> tracks) {
  messages::WorldState w;
  w.t_ns = At(tau);
  w.tracks = std::move(tracks);
  return w;
}

messages::Event Event(double tau, messages::EventKind kind, const std::string& subject) {
  messages::Event e;
  e.t_ns = At(tau);
  e.kind = kind;
  e.subject = subject;
  return e;
}

// A finish line across x = 2 (r1 crosses it at tau = 2 s).
field::Line Finish() {
  field::Line l;
  l.name = "finish";
  l.a = {2.0, -5.0};
  l.b = {2.0, 5.0};
  return l;
}

RunScorer Scorer() { return RunScorer(Truth, kStart, kSeconds, 2); }

TEST(RunScorer, KnownOffsetsGiveKnownErrors) {
  RunScorer s = Scorer();
  // r1: 3-4-5 mm off every time, yaw 0.01 rad off; r2: 10, 0 and 25 mm off, yaw 0.02 rad off
  // across the wrap (2 pi + 0.02).
  s.OnTracks(State(1, {TrackAt("r1", 1, 0.003, 0.004, 0.01), TrackAt("r2", 1, -0.006, 0.008, 2 * M_PI + 0.02)}));
  s.OnTracks(State(2, {TrackAt("r1", 2, -0.004, 0.003, 0.01), TrackAt("r2", 2, 0, 0, 2 * M_PI + 0.02)}));
  s.OnTracks(State(3, {TrackAt("r1", 3, 0.005, 0, 0.01), TrackAt("r2", 3, 0.024, -0.007, 2 * M_PI + 0.02)}));
  const RunScore r = s.Score({"r1", "r2"}, Finish());
  ASSERT_EQ(r.robots.size(), 2u);
  EXPECT_EQ(r.robots[0].robot, "r1");
  EXPECT_EQ(r.robots[0].samples, 3u);
  EXPECT_NEAR(r.robots[0].mean_mm, 5.0, 1e-6);
  EXPECT_NEAR(r.robots[0].p95_mm, 5.0, 1e-6);
  EXPECT_NEAR(r.robots[0].max_mm, 5.0, 1e-6);
  EXPECT_NEAR(r.robots[0].mean_yaw_deg, 0.01 * 180 / M_PI, 1e-6);
  EXPECT_EQ(r.robots[1].samples, 3u);
  EXPECT_NEAR(r.robots[1].mean_mm, 35.0 / 3, 1e-6);
  EXPECT_NEAR(r.robots[1].p95_mm, 10.0, 1e-6) << "nearest rank below: sorted[floor(0.95 * 2)]";
  EXPECT_NEAR(r.robots[1].max_mm, 25.0, 1e-6);
  EXPECT_NEAR(r.robots[1].mean_yaw_deg, 0.02 * 180 / M_PI, 1e-6);
  EXPECT_NEAR(s.MeanErrorMm(), (15.0 + 35.0) / 6, 1e-6);
}

TEST(RunScorer, TentativeTracksTracksBeforeTheStartAndUnknownRobotsAreNotScored) {
  RunScorer s = Scorer();
  s.OnTracks(State(-1, {TrackAt("r1", -1, 1.0, 0, 0)}));  // before the robots drive
  s.OnTracks(State(4, {TrackAt("r1", 4, 1.0, 0, 0, messages::TrackState::kTentative)}));
  messages::Track ghost = TrackAt("r1", 4, 0, 0, 0);
  ghost.robot = "r9";
  s.OnTracks(State(4, {ghost, TrackAt("r1", 4, 0.002, 0, 0)}));
  const RunScore r = s.Score({"r1", "r2"}, Finish());
  EXPECT_EQ(r.robots[0].samples, 1u);
  EXPECT_NEAR(r.robots[0].mean_mm, 2.0, 1e-6);
  EXPECT_EQ(r.robots[1].samples, 0u) << "no track of r2";
  EXPECT_EQ(r.robots[1].mean_mm, 0.0);
}

TEST(RunScorer, ADuplicateTrackIsCounted) {
  RunScorer s = Scorer();
  auto with_zones = [](messages::WorldState w, uint64_t frames) {
    w.zones.resize(2);
    w.zones[0].node_id = "zone1";
    w.zones[0].frames = frames;
    w.zones[1].node_id = "zone2";
    w.zones[1].frames = frames + 1;
    return w;
  };
  s.OnWorld(with_zones(State(1, {TrackAt("r1", 1, 0, 0, 0), TrackAt("r2", 1, 0, 0, 0)}), 10));
  s.OnWorld(with_zones(State(2, {TrackAt("r1", 2, 0, 0, 0), TrackAt("r1", 2, 0.3, 0, 0)}), 20));  // r1 twice
  messages::Track third = TrackAt("r1", 3, 0, 0, 0);
  third.robot = "r3";
  s.OnWorld(with_zones(State(3, {TrackAt("r1", 3, 0, 0, 0), TrackAt("r2", 3, 0, 0, 0), third}), 30));  // 3 tracks, 2 robots
  s.OnWorld(with_zones(State(4, {TrackAt("r1", 4, 0, 0, 0)}), 40));
  const RunScore r = s.Score({"r1", "r2"}, Finish());
  EXPECT_EQ(r.world_states, 4u);
  EXPECT_EQ(r.duplicate_states, 2u);
  ASSERT_EQ(r.zones.size(), 2u);
  EXPECT_EQ(r.zones.at("zone1").received, 40u) << "the latest counts";
  EXPECT_EQ(r.zones.at("zone2").received, 41u);
  EXPECT_EQ(s.last_world().tracks.size(), 1u);
  EXPECT_FALSE(Passed(r, 2)) << "duplicates fail the run";
}

TEST(RunScorer, EventsCountOnlyWhileTheRobotsDriveExceptHandovers) {
  RunScorer s = Scorer();
  s.OnEvent(Event(-1, messages::EventKind::kHandover, "r1"));
  s.OnEvent(Event(5, messages::EventKind::kHandover, "r2"));
  s.OnEvent(Event(12, messages::EventKind::kHandover, "r1"));
  s.OnEvent(Event(-0.5, messages::EventKind::kLineCross, "r1"));
  s.OnEvent(Event(0, messages::EventKind::kLineCross, "r1"));  // at the start: in the run
  s.OnEvent(Event(9.99, messages::EventKind::kLineCross, "r1"));
  s.OnEvent(Event(10, messages::EventKind::kLineCross, "r1"));  // at the end: out
  s.OnEvent(Event(3, messages::EventKind::kRegionEnter, "r2"));
  s.OnEvent(Event(11, messages::EventKind::kRegionEnter, "r2"));
  s.OnEvent(Event(0, messages::EventKind::kTrackLost, "r1"));  // at the start: not a break while driving
  s.OnEvent(Event(5, messages::EventKind::kTrackLost, "r2"));
  s.OnEvent(Event(10.5, messages::EventKind::kTrackLost, "r2"));
  s.OnEvent(Event(5, messages::EventKind::kZoneStale, "zone1"));
  EXPECT_EQ(s.handovers(), 3u);
  const RunScore r = s.Score({"r1", "r2"}, Finish());
  EXPECT_EQ(r.handovers, 3u);
  EXPECT_EQ(r.robots[0].finish_crossings, 2u);
  EXPECT_EQ(r.robots[1].finish_crossings, 0u);
  EXPECT_EQ(r.robots[0].corner_visits, 0u);
  EXPECT_EQ(r.robots[1].corner_visits, 1u);
  EXPECT_EQ(r.tracks_lost_during_run, 1u);
}

TEST(TrueCrossings, CountsTheTruePathsCrossings) {
  // r1 crosses x = 2 once (tau = 2 s); r2 oscillates x = 2.5 + sin(pi tau / 2), crossing it
  // where the sine is -0.5: tau = 7/3, 11/3, 19/3, 23/3 within 10 s; r3 never.
  auto truth = [](double tau) {
    return std::vector<sim::RobotState>{
        {"r1", 1 + 0.5 * tau, 1.0, 0}, {"r2", 2.5 + std::sin(M_PI * tau / 2), 0.0, 0}, {"r3", 4.0, 0.0, 0}};
  };
  const auto c = TrueCrossings(truth, Finish(), kSeconds, 0.005);
  EXPECT_EQ(c.at("r1"), 1);
  EXPECT_EQ(c.at("r2"), 4);
  EXPECT_EQ(c.at("r3"), 0);
  // The scorer uses the same on its run's truth.
  const RunScore r = Scorer().Score({"r1", "r2"}, Finish());
  EXPECT_EQ(r.robots[0].finish_crossings_truth, 1);
  EXPECT_EQ(r.robots[1].finish_crossings_truth, 0);
}

TEST(SummaryJson, HoldsTheFiguresUnderTheirNames) {
  RunScorer s = Scorer();
  s.OnTracks(State(1, {TrackAt("r1", 1, 0.003, 0.004, 0)}));
  messages::WorldState w = State(1, {TrackAt("r1", 1, 0, 0, 0)});
  w.zones.resize(1);
  w.zones[0].node_id = "zone1";
  w.zones[0].frames = 7;
  s.OnWorld(w);
  s.OnEvent(Event(2, messages::EventKind::kHandover, "r1"));
  s.OnEvent(Event(2, messages::EventKind::kLineCross, "r1"));
  const RunScore r = s.Score({"r1", "r2"}, Finish());
  EXPECT_TRUE(Passed(r, 1));
  EXPECT_FALSE(Passed(r, 2)) << "a zone that delivered nothing fails the run";
  const auto j = SummaryJson(r, {"/tmp/a.mcap"});
  EXPECT_EQ(j["robots"]["r1"]["samples"], 1);
  EXPECT_NEAR(j["robots"]["r1"]["mean_mm"].get<double>(), 5.0, 1e-6);
  EXPECT_EQ(j["robots"]["r1"]["finish_crossings"], 1);
  EXPECT_EQ(j["robots"]["r1"]["finish_crossings_truth"], 1);
  EXPECT_EQ(j["robots"]["r2"]["samples"], 0);
  EXPECT_EQ(j["zones"]["zone1"]["frames"], 7);
  EXPECT_EQ(j["handovers"], 1);
  EXPECT_EQ(j["duplicates"], 0);
  EXPECT_EQ(j["tracks_lost_during_run"], 0);
  EXPECT_EQ(j["world_states"], 1);
  EXPECT_EQ(j["logs"], nlohmann::json::array({"/tmp/a.mcap"}));
}

TEST(RunScorer, ZoneFramesFromTheCameraToTheAggregator) {
  RunScorer s = Scorer();
  auto status = [](const std::string& node, uint64_t frames, uint64_t dropped, uint64_t bad, messages::CameraState state) {
    messages::NodeStatus st;
    st.node_id = node;
    st.frames = frames;
    st.dropped_frames = dropped;
    st.bad_frames = bad;
    st.dropped_messages = 2;
    st.camera_state = state;
    return st;
  };
  s.OnStatus(status("zone1", 100, 3, 0, messages::CameraState::kOk));
  s.OnStatus(status("zone2", 380, 20, 0, messages::CameraState::kEnded));
  EXPECT_FALSE(s.AllZonesFinal(2)) << "zone1 still runs";
  s.OnStatus(status("zone1", 390, 9, 1, messages::CameraState::kEnded));
  EXPECT_TRUE(s.AllZonesFinal(2));
  messages::WorldState w = State(1, {});
  w.zones.resize(2);
  w.zones[0].node_id = "zone1";
  w.zones[0].frames = 385;
  w.zones[1].node_id = "zone2";
  w.zones[1].frames = 380;
  s.OnZoneCounts(w);
  const RunScore r = s.Score({"r1"}, Finish());
  EXPECT_EQ(r.world_states, 0u) << "a world state after the run gives only the counts";
  const ZoneFrames& z1 = r.zones.at("zone1");
  EXPECT_EQ(z1.captured, 400u);
  EXPECT_EQ(z1.processed, 390u);
  EXPECT_EQ(z1.dropped, 9u);
  EXPECT_EQ(z1.unreadable, 1u);
  EXPECT_EQ(z1.link_dropped, 2u);
  EXPECT_EQ(z1.received, 385u);
  EXPECT_TRUE(z1.final);
  const auto j = SummaryJson(r, {});
  EXPECT_EQ(j["zones"]["zone2"]["frames"], 380);
  EXPECT_EQ(j["zones"]["zone2"]["captured"], 400);
  EXPECT_EQ(j["zones"]["zone2"]["dropped"], 20);
}

TEST(BeliefJson, ReportsTheEvaluationBesideWhatWasInjected) {
  BeliefScore b;
  b.self.robot = "r1";
  b.self.matched = 42;
  b.self.position_m.mean = 0.036;
  b.self.bias_x_m = 0.0301;
  b.self.bias_y_m = -0.0199;
  auto j = BeliefJson(b, 0.03, -0.02, 5);
  EXPECT_EQ(j["robot"], "r1");
  EXPECT_EQ(j["poses"], 42);
  EXPECT_NEAR(j["ape_mean_mm"].get<double>(), 36.0, 1e-9);
  EXPECT_NEAR(j["bias_x_mm"].get<double>(), 30.1, 1e-9);
  EXPECT_NEAR(j["injected_y_mm"].get<double>(), -20.0, 1e-9);
  EXPECT_EQ(j["phantoms_sent"], 5);
  EXPECT_FALSE(j.contains("hallucinations")) << "no objects reported";
  b.objects = eval::ObjectResult{};
  b.objects->hallucinations = 4;
  b.objects->truth = 10;
  b.objects->oversights = 1;
  j = BeliefJson(b, 0.03, -0.02, 5);
  EXPECT_EQ(j["hallucinations"], 4);
  EXPECT_NEAR(j["oversight_rate"].get<double>(), 0.1, 1e-12);
}

// Node detections are scored at their own instant (Detection::t_capture_ns) and at the frame's
// time: a detection placed where its robot is 20 ms after the frame's time is exact at its own
// instant and 10 mm off (r1 at 0.5 m/s) at the frame's; without an instant both are the frame's.
TEST(RunScorer, DetectionsAreScoredAtTheirOwnInstantAndAtTheFramesTime) {
  RunScorer s = Scorer();
  messages::ZoneFrame f;
  f.node_id = "zone1";
  f.t_capture_ns = At(3);
  const auto detection = [](const std::string& robot, double tau, int64_t own_ns) {
    messages::Detection d;
    d.robot = robot;
    for (const auto& r : Truth(tau)) {
      if (r.name == robot) d.x = r.x, d.y = r.y;
    }
    d.t_capture_ns = own_ns;
    return d;
  };
  f.detections = {detection("r1", 3.02, At(3.02)), detection("r2", 3.0, 0)};
  f.detections.push_back(detection("r1", 3.0, 0));
  f.detections.back().robot = "";  // an unnamed tag: not a robot's
  s.OnZoneFrame(f);
  messages::ZoneFrame before = f;
  before.t_capture_ns = At(-1);  // before the robots drive: not scored
  s.OnZoneFrame(before);
  const DetectionTiming d = s.Score({"r1", "r2"}, Finish()).detections;
  EXPECT_EQ(d.samples, 2u);
  EXPECT_EQ(d.own_instants, 1u);
  EXPECT_NEAR(d.own_mean_mm, 0, 1e-6);
  EXPECT_NEAR(d.frame_mean_mm, (10.0 + 0) / 2, 1e-6);
  const auto j = SummaryJson(s.Score({"r1", "r2"}, Finish()), {});
  EXPECT_EQ(j["detections"]["samples"], 2);
  EXPECT_NEAR(j["detections"]["frame_mean_mm"].get<double>(), 5.0, 1e-6);
}

}  // namespace
}  // namespace birdseye::demo
