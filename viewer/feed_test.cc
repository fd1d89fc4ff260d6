// The viewer's feeds without a window: each is driven as the app's loop does (Advance, then
// read the model) against exact synthetic truth, a recording written here, or a PUB socket.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "core/record/recorder.h"
#include "core/util/config_error.h"
#include "core/wire/schemas.h"
#include "core/wire/wire.h"
#include "viewer/aggregator_feed.h"
#include "viewer/node_feed.h"
#include "viewer/replay_feed.h"
#include "viewer/synthetic_feed.h"

namespace birdseye::viewer {
namespace {

namespace fs = std::filesystem;

field::FieldLayout SixByFour() {
  field::FieldLayout f;
  f.width = 6;
  f.length = 4;
  return f;
}

TEST(SyntheticFeed, RobotsAreOnTheirCirclesAtTimeT) {
  field::FieldLayout f = SixByFour();
  std::vector<vision::Zone> zones;
  MakeSyntheticSite(3, 6, &f, &zones);
  ASSERT_EQ(f.robots.size(), 3u);
  Model model(f, 10);
  SyntheticFeed feed(6);
  for (int k = 0; k < 4; ++k) feed.Advance(0.5, &model);
  const auto& w = model.state();
  EXPECT_EQ(w.t_ns, 2'000'000'000);
  ASSERT_EQ(w.tracks.size(), 3u);
  // Centres, radii and angles worked out by hand from the documented formula at t = 2 s
  // (angle 0.5 t + i): r1 about (0.9, 0.6) r 0.2 at 1 rad, r2 about (2.454, 2.308) r 0.29 at
  // 2 rad, r3 about (4.008, 1.216) r 0.38 at 3 rad.
  const double cx[] = {0.9, 2.454, 4.008}, cy[] = {0.6, 2.308, 1.216}, r[] = {0.2, 0.29, 0.38};
  for (int i = 0; i < 3; ++i) {
    const auto& t = w.tracks[i];
    EXPECT_EQ(t.robot, "r" + std::to_string(i + 1));
    EXPECT_EQ(t.tag, 100 + i);
    EXPECT_EQ(t.state, messages::TrackState::kConfirmed);
    EXPECT_NEAR(t.x, cx[i] + r[i] * std::cos(1.0 + i), 1e-12) << t.robot;
    EXPECT_NEAR(t.y, cy[i] + r[i] * std::sin(1.0 + i), 1e-12) << t.robot;
  }
  // The velocity is the motion's (central difference) and the heading points along it.
  const auto before = SyntheticWorld(f, 6, 2.0 - 1e-4), after = SyntheticWorld(f, 6, 2.0 + 1e-4);
  for (int i = 0; i < 3; ++i) {
    const auto& t = w.tracks[i];
    EXPECT_NEAR(t.vx, (after.tracks[i].x - before.tracks[i].x) / 2e-4, 1e-6) << t.robot;
    EXPECT_NEAR(t.vy, (after.tracks[i].y - before.tracks[i].y) / 2e-4, 1e-6) << t.robot;
    EXPECT_NEAR(std::remainder(std::atan2(t.vy, t.vx) - t.yaw, 2 * M_PI), 0, 1e-12) << t.robot;
  }
  // Trails: one point per Advance.
  EXPECT_EQ(model.trails().at("r1").size(), 4u);
  ASSERT_EQ(w.zones.size(), 6u);
  for (int z = 0; z < 6; ++z) EXPECT_EQ(w.zones[z].stale, z == 1) << w.zones[z].node_id;
}

TEST(SyntheticFeed, AFixedStepIgnoresTheWallTime) {
  field::FieldLayout f = SixByFour();
  std::vector<vision::Zone> zones;
  MakeSyntheticSite(2, 2, &f, &zones);
  Model model(f, 10);
  SyntheticFeed feed(2, 1.0 / 30);
  for (int k = 0; k < 30; ++k) feed.Advance(k % 2 ? 0.5 : 0.001, &model);
  EXPECT_DOUBLE_EQ(feed.time_s(), 1.0);
  EXPECT_EQ(model.state().t_ns, 1'000'000'000);
  EXPECT_NEAR(model.state().tracks[0].x, 0.9 + 0.2 * std::cos(0.5), 1e-12);
}

TEST(SyntheticFeed, SiteIsAGridOfCamerasEachSeeingItsCell) {
  field::FieldLayout f;  // no size: 6 x 4 m
  f.robots.push_back({"someone", 7, 0.1, 0.1, 0, 0});
  std::vector<vision::Zone> zones;
  MakeSyntheticSite(2, 6, &f, &zones);
  EXPECT_EQ(f.width, 6);
  EXPECT_EQ(f.length, 4);
  ASSERT_EQ(f.robots.size(), 2u);
  EXPECT_EQ(f.robots[1].name, "r2");
  ASSERT_EQ(zones.size(), 6u);  // 3 x 2 cells of 2 x 2 m
  // zone1 sits over the cell centred at (1, 1): fx = 960 * 2 / 2.4 = 800 px at 2 m, so the
  // 959 x 539 px border spans +-479.5 / 400 m by +-269.5 / 400 m on the floor.
  const auto fp = ZoneFootprint(zones[0]);
  ASSERT_FALSE(fp.empty());
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const auto& p : fp) {
    min_x = std::min(min_x, p.x());
    max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y());
    max_y = std::max(max_y, p.y());
  }
  EXPECT_NEAR(min_x, 1 - 479.5 / 400, 1e-9);
  EXPECT_NEAR(max_x, 1 + 479.5 / 400, 1e-9);
  EXPECT_NEAR(min_y, 1 - 269.5 / 400, 1e-9);
  EXPECT_NEAR(max_y, 1 + 269.5 / 400, 1e-9);
  EXPECT_EQ(zones[5].name, "zone6");
  EXPECT_NEAR(zones[5].polygon_from_camera.translation().x(), 5, 1e-12);
  EXPECT_NEAR(zones[5].polygon_from_camera.translation().y(), 3, 1e-12);
}

messages::ZoneFrame TwoDetectionFrame() {
  messages::ZoneFrame f;
  f.node_id = "zone3";
  f.seq = 41;
  f.t_capture_ns = 7'000'000'123;
  f.t_sent_ns = 7'010'000'000;
  for (int i = 0; i < 2; ++i) {
    messages::Detection d;
    d.tag = 100 + i;
    d.robot = "r" + std::to_string(i + 1);
    d.x = 1.25 + i;
    d.y = 0.5 - i * 0.25;
    d.yaw = 0.3 * (i + 1);
    d.cov_xy << 1e-6 * (i + 1), 2e-7, 2e-7, 3e-6;
    d.yaw_var = 1e-4 * (i + 1);
    f.detections.push_back(d);
  }
  return f;
}

void ExpectWorldOfTwoDetectionFrame(const messages::WorldState& w) {
  const auto f = TwoDetectionFrame();
  EXPECT_EQ(w.t_ns, f.t_capture_ns);
  ASSERT_EQ(w.tracks.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const auto& t = w.tracks[i];
    const auto& d = f.detections[i];
    EXPECT_EQ(t.robot, d.robot);
    EXPECT_EQ(t.tag, d.tag);
    EXPECT_EQ(t.x, d.x);
    EXPECT_EQ(t.y, d.y);
    EXPECT_EQ(t.yaw, d.yaw);
    EXPECT_EQ(t.cov_xy, d.cov_xy);
    EXPECT_EQ(t.yaw_var, d.yaw_var);
    EXPECT_EQ(t.vx, 0);
    EXPECT_EQ(t.vy, 0);
    EXPECT_EQ(t.state, messages::TrackState::kConfirmed);
    EXPECT_EQ(t.last_seen_ns, f.t_capture_ns);
    EXPECT_EQ(t.zones, std::vector<std::string>{"zone3"});
  }
  ASSERT_EQ(w.zones.size(), 1u);
  EXPECT_EQ(w.zones[0].node_id, "zone3");
  EXPECT_FALSE(w.zones[0].stale);
  EXPECT_EQ(w.zones[0].last_frame_ns, f.t_capture_ns);
  EXPECT_EQ(w.zones[0].frames, 42u);
}

TEST(NodeFeed, EachDetectionIsOneConfirmedTrackInTheNodesZone) {
  ExpectWorldOfTwoDetectionFrame(WorldFromZoneFrame(TwoDetectionFrame()));
  messages::ZoneFrame empty;
  empty.node_id = "zone1";
  const auto w = WorldFromZoneFrame(empty);
  EXPECT_TRUE(w.tracks.empty());
  ASSERT_EQ(w.zones.size(), 1u);
  EXPECT_EQ(w.zones[0].frames, 1u);
}

// Publishes on pub and advances the feed until done() or 3 s.
template <typename Publish, typename Done>
bool PumpUntil(Feed* feed, Model* model, Publish publish, Done done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (std::chrono::steady_clock::now() < deadline) {
    publish();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    feed->Advance(0.005, model);
    if (done()) return true;
  }
  return false;
}

void Send(zmq::socket_t* pub, const std::string& topic, const std::string& body) {
  pub->send(zmq::buffer(topic), zmq::send_flags::sndmore);
  pub->send(zmq::buffer(body), zmq::send_flags::none);
}

// A PUB socket bound at endpoint, as the aggregator's or a node's.
zmq::socket_t BoundPub(zmq::context_t* ctx, const std::string& endpoint) {
  zmq::socket_t pub(*ctx, zmq::socket_type::pub);
  pub.set(zmq::sockopt::linger, 0);
  pub.bind(endpoint);
  return pub;
}

TEST(NodeFeed, FramesFromTheNodesSocketReachTheModel) {
  zmq::context_t ctx;
  zmq::socket_t pub = BoundPub(&ctx, "inproc://node_feed_test");
  NodeFeed feed(&ctx, "inproc://node_feed_test");
  EXPECT_EQ(feed.Describe(), "inproc://node_feed_test (one node)");
  Model model(SixByFour());
  const bool arrived = PumpUntil(&feed, &model, [&] { Send(&pub, wire::kTopicFrame, wire::Encode(TwoDetectionFrame())); },
                                 [&] { return !model.state().tracks.empty(); });
  ASSERT_TRUE(arrived);
  ExpectWorldOfTwoDetectionFrame(model.state());
}

TEST(AggregatorFeed, PublishedMessagesReachTheModel) {
  zmq::context_t ctx;
  zmq::socket_t pub = BoundPub(&ctx, "inproc://aggregator_feed_test");
  AggregatorFeed feed(&ctx, "inproc://aggregator_feed_test");
  EXPECT_TRUE(feed.recorded());
  EXPECT_EQ(feed.Describe(), "inproc://aggregator_feed_test");
  messages::WorldState w;
  w.t_ns = 9'000'000'000;
  messages::Track t;
  t.robot = "r7";
  t.tag = 107;
  t.x = 1.5;
  t.y = 2.25;
  t.state = messages::TrackState::kConfirmed;
  w.tracks.push_back(t);
  messages::Event e;
  e.t_ns = w.t_ns;
  e.kind = messages::EventKind::kLineCross;
  e.subject = "r7";
  messages::NodeStatus s;
  s.node_id = "zone2";
  s.fps = 29.5;
  messages::Belief b;
  b.robot = "r7";
  b.t_ns = w.t_ns;
  b.has_pose = true;
  b.x = 1.6;
  Model model(SixByFour());
  const bool arrived = PumpUntil(
      &feed, &model,
      [&] {
        Send(&pub, wire::kTopicWorld, "garbage");  // malformed: counted, not fed
        Send(&pub, wire::kTopicWorld, wire::Encode(w));
        Send(&pub, wire::kTopicEvent, wire::Encode(e));
        Send(&pub, wire::kTopicStatus, wire::Encode(s));
        Send(&pub, wire::kTopicBelief, wire::Encode(b));
        Send(&pub, wire::kTopicFrame, wire::Encode(TwoDetectionFrame()));  // not subscribed
      },
      [&] { return model.state().t_ns == w.t_ns && !model.events().empty() && model.statuses().count("zone2") && !model.CurrentBeliefs().empty(); });
  ASSERT_TRUE(arrived);
  ASSERT_EQ(model.state().tracks.size(), 1u);
  EXPECT_EQ(model.state().tracks[0].robot, "r7");
  EXPECT_EQ(model.state().tracks[0].x, 1.5);
  EXPECT_EQ(model.state().tracks[0].y, 2.25);
  EXPECT_EQ(model.events().back().kind, messages::EventKind::kLineCross);
  EXPECT_EQ(model.statuses().at("zone2").fps, 29.5);
  EXPECT_EQ(model.CurrentBeliefs()[0].x, 1.6);
  EXPECT_GE(feed.malformed(), 1u);
}

TEST(AggregatorFeed, AnEndpointThatCannotBeConnectedIsAConfigError) {
  zmq::context_t ctx;
  try {
    AggregatorFeed feed(&ctx, "nonsense://here");
    FAIL() << "connected to nonsense";
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--subscribe"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nonsense://here"), std::string::npos) << e.what();
  }
}

// A recording of 3 s at 10 Hz from t0: r1 at x = 0.1 k m at state k; events at 0.5 and 1.5 s;
// r1's beliefs at 1.8 s (x 10) and 2.3 s (x 20).
class ReplayFeedTest : public testing::Test {
 protected:
  static constexpr int64_t kT0 = 5'000'000'000, kStep = 100'000'000;
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "viewer_feed_test";
    fs::remove_all(dir_);
    record::RecorderOptions o;
    o.dir = (dir_ / "log").string();
    record::Recorder r(o);
    std::string why;
    ASSERT_TRUE(r.Start(&why)) << why;
    const auto ws = wire::SchemaFor(wire::SchemaId::kWorldState), es = wire::SchemaFor(wire::SchemaId::kEvent),
               bs = wire::SchemaFor(wire::SchemaId::kBelief);
    const int wch = r.AddChannel(wire::kTopicWorld, ws.name, ws.encoding, ws.data);
    const int ech = r.AddChannel(wire::kTopicEvent, es.name, es.encoding, es.data);
    const int bch = r.AddChannel(wire::kTopicBelief, bs.name, bs.encoding, bs.data);
    for (int k = 0; k <= 30; ++k) {
      messages::WorldState w;
      w.t_ns = kT0 + k * kStep;
      messages::Track t;
      t.robot = "r1";
      t.x = 0.1 * k;
      t.state = messages::TrackState::kConfirmed;
      w.tracks.push_back(t);
      r.Write(wch, w.t_ns, w.t_ns, wire::Encode(w));
      if (k == 5 || k == 15) {
        messages::Event e;
        e.t_ns = w.t_ns;
        // Two kinds, so the test sees which of the two the seek kept.
        e.kind = k == 5 ? messages::EventKind::kRegionEnter : messages::EventKind::kRegionLeave;
        e.subject = "r1";
        r.Write(ech, e.t_ns, e.t_ns, wire::Encode(e));
      }
      if (k == 18 || k == 23) {
        messages::Belief b;
        b.robot = "r1";
        b.t_ns = w.t_ns;
        b.has_pose = true;
        b.x = k == 18 ? 10 : 20;
        r.Write(bch, b.t_ns, b.t_ns, wire::Encode(b));
      }
    }
    r.Close();
  }
  static ReplayFeed Open(const ReplayOptions& o) { return ReplayFeed(LoadRecording((dir_ / "log").string()), "log", o); }
  static fs::path dir_;
};
fs::path ReplayFeedTest::dir_;

TEST_F(ReplayFeedTest, SeekHoldsTheTrailWindowsStates) {
  ReplayOptions o;
  o.start_s = 2.0;
  o.trail_s = 1.0;
  o.playing = false;
  ReplayFeed feed = Open(o);
  EXPECT_DOUBLE_EQ(feed.length_s(), 3.0);
  ASSERT_NE(feed.replay(), nullptr);
  Model model(SixByFour(), 10);
  feed.Advance(0.1, &model);
  EXPECT_EQ(model.state().t_ns, kT0 + 20 * kStep);
  ASSERT_EQ(model.state().tracks.size(), 1u);
  EXPECT_DOUBLE_EQ(model.state().tracks[0].x, 2.0);
  // The window (1, 2] s: states 10..20 (the one exactly 1 s before included), the event at
  // 1.5 s, the belief at 1.8 s (not the one at 2.3 s, still to come).
  const auto& trail = model.trails().at("r1");
  ASSERT_EQ(trail.size(), 11u);
  EXPECT_EQ(trail.front().t_ns, kT0 + 10 * kStep);
  EXPECT_DOUBLE_EQ(trail.front().x, 1.0);
  EXPECT_DOUBLE_EQ(trail.back().x, 2.0);
  ASSERT_EQ(model.events().size(), 1u);
  EXPECT_EQ(model.events()[0].kind, messages::EventKind::kRegionLeave);  // the event at 1.5 s
  const auto beliefs = model.CurrentBeliefs();
  ASSERT_EQ(beliefs.size(), 1u);
  EXPECT_EQ(beliefs[0].x, 10);
  // Seeking again gives the same model, not one with more history.
  feed.Seek(2.0);
  feed.Advance(0.1, &model);
  EXPECT_EQ(model.trails().at("r1").size(), 11u);
  EXPECT_EQ(model.events().size(), 1u);
}

TEST_F(ReplayFeedTest, PlayPauseStepAndSeekMoveThePosition) {
  ReplayOptions o;
  o.start_s = 2.0;
  o.speed = 2.0;
  o.trail_s = 1.0;
  ReplayFeed feed = Open(o);
  Model model(SixByFour(), 10);
  feed.Advance(0.25, &model);  // 0.25 s at 2x
  EXPECT_DOUBLE_EQ(feed.position_s(), 2.5);
  EXPECT_EQ(model.state().t_ns, kT0 + 25 * kStep);
  feed.set_playing(false);
  feed.Advance(0.25, &model);
  EXPECT_DOUBLE_EQ(feed.position_s(), 2.5);
  feed.Step();
  EXPECT_FALSE(feed.playing());
  EXPECT_NEAR(feed.position_s(), 2.5 + 1.0 / 30, 1e-12);
  feed.Advance(0.25, &model);
  EXPECT_EQ(model.state().t_ns, kT0 + 25 * kStep);  // 2.533 s: still the 2.5 s state
  feed.Seek(0.45);
  feed.Advance(0.25, &model);
  EXPECT_EQ(model.state().t_ns, kT0 + 4 * kStep);
  feed.Seek(100);
  EXPECT_DOUBLE_EQ(feed.position_s(), 3.0);
  feed.set_playing(true);
  feed.Advance(1.0, &model);  // stops at the end
  EXPECT_DOUBLE_EQ(feed.position_s(), 3.0);
  EXPECT_EQ(model.state().t_ns, kT0 + 30 * kStep);
}

TEST_F(ReplayFeedTest, HoldKeepsThePositionForScreenshots) {
  ReplayOptions o;
  o.start_s = 1.0;
  o.hold = true;
  ReplayFeed feed = Open(o);
  Model model(SixByFour(), 10);
  for (int k = 0; k < 5; ++k) feed.Advance(0.5, &model);
  EXPECT_DOUBLE_EQ(feed.position_s(), 1.0);
  EXPECT_EQ(model.state().t_ns, kT0 + 10 * kStep);
  EXPECT_TRUE(feed.playing());
}

TEST_F(ReplayFeedTest, BadRecordingsAndPositionsAreNamed) {
  ReplayOptions o;
  o.start_s = 3.5;
  try {
    Open(o);
    FAIL() << "--time past the end accepted";
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--time: expected 0..3 s"), std::string::npos) << e.what();
  }
  const std::string empty = (dir_ / "empty").string();
  fs::create_directories(empty);
  try {
    LoadRecording(empty);
    FAIL() << "an empty folder loaded";
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(empty), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--replay"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace birdseye::viewer
