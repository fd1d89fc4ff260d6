#include "logtool/refuse.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include "aggregator/ingest_router.h"
#include "core/geometry/pose.h"
#include "core/record/log_reader.h"
#include "core/record/recorder.h"
#include "core/wire/wire.h"

namespace birdseye::logtool {
namespace {

namespace fs = std::filesystem;

constexpr int64_t kT0 = 1'750'000'000'000'000'000;  // the session's start, aggregator clock (2025)
constexpr int64_t kFrameNs = 33'333'333;             // 30 Hz capture
constexpr double kSeconds = 6;

// Exact robot motion, aggregator clock: r1 drives along x through all three zones, r2 circles
// in the middle (centripetal acceleration 0.5 m/s^2), r3 drives back along x.
struct Truth {
  double x, y, yaw;
};
Truth TruthAt(const std::string& robot, int64_t t_ns) {
  const double t = (t_ns - kT0) * 1e-9;
  if (robot == "r1") return {0.2 + 0.4 * t, 0.5, 0.0};
  if (robot == "r2") return {1.5 + 0.5 * std::cos(t), 1.5 + 0.5 * std::sin(t), geometry::WrapAngle(t + M_PI / 2)};
  return {2.8 - 0.3 * t, 0.2, M_PI};
}

field::FieldLayout Layout() {
  field::FieldLayout f;
  f.robots = {{"r1", 100, 0.1, 0.1, 0, 0.1}, {"r2", 101, 0.1, 0.1, 0, 0.1}, {"r3", 102, 0.1, 0.1, 0, 0.1}};
  f.regions = {{"middle", {{1.2, 0}, {1.8, 0}, {1.8, 3}, {1.2, 3}}}};
  f.lines = {{"finish", {2.0, -1}, {2.0, 3}}};
  return f;
}

struct Zone {
  std::string id;
  double x_min, x_max;  // what it sees, m
  int64_t clock_offset_ns;  // aggregator minus node
};
const std::vector<Zone> kZones = {{"a", -1, 1.2, 0}, {"b", 0.8, 2.2, 0}, {"c", 1.8, 4, 20'000'000}};

// A session of 3 zones x 30 Hz x 6 s recorded through the router as the live aggregator would:
// receipts 4..9 ms after capture (seeded jitter, so zones' frames arrive out of capture order),
// a node status with zone c's clock offset first, a belief of r1 per second, world ticks at
// 30 Hz between frames.
void RecordSession(const std::string& dir, const field::FieldLayout& layout) {
  struct Input {
    int64_t t_ns;
    std::string topic, bytes;  // topic "" : a tick
  };
  std::vector<Input> inputs;
  messages::NodeStatus status;
  status.node_id = "c";
  status.clock_offset_ns = kZones[2].clock_offset_ns;
  inputs.push_back({kT0, wire::kTopicStatus, wire::Encode(status)});
  std::mt19937 rng(7);
  std::uniform_int_distribution<int64_t> jitter(0, 5'000'000);
  const std::map<std::string, int> tags = {{"r1", 100}, {"r2", 101}, {"r3", 102}};
  for (int64_t t = kT0 + 10'000'000; t < kT0 + static_cast<int64_t>(kSeconds * 1e9); t += kFrameNs) {
    for (const auto& z : kZones) {
      messages::ZoneFrame f;
      f.node_id = z.id;
      f.t_capture_ns = t - z.clock_offset_ns;
      f.t_sent_ns = f.t_capture_ns + 3'000'000;
      for (const auto& [robot, tag] : tags) {
        const Truth p = TruthAt(robot, t);
        if (p.x < z.x_min || p.x > z.x_max) continue;
        messages::Detection d;
        d.tag = tag;
        d.robot = robot;
        d.x = p.x;
        d.y = p.y;
        d.yaw = p.yaw;
        d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;  // 1 mm
        d.yaw_var = 1e-4;
        f.detections.push_back(d);
      }
      inputs.push_back({t + 4'000'000 + jitter(rng), wire::kTopicFrame, wire::Encode(f)});
    }
    inputs.push_back({t + 15'000'000, "", ""});
    if ((t - kT0) % 1'000'000'000 < kFrameNs) {
      messages::Belief b;
      b.robot = "r1";
      b.t_ns = t;
      b.has_pose = true;
      b.x = TruthAt("r1", t).x + 0.05;
      inputs.push_back({t + 2'000'000, wire::kTopicBelief, wire::Encode(b)});
    }
  }
  std::stable_sort(inputs.begin(), inputs.end(), [](const Input& a, const Input& b) { return a.t_ns < b.t_ns; });
  record::RecorderOptions ro;
  ro.dir = dir;
  ro.segment_seconds = 2;  // several segments, read as one recording
  record::Recorder recorder(ro);
  std::string why;
  ASSERT_TRUE(recorder.Start(&why)) << why;
  aggregator::RecorderSink sink(&recorder);
  aggregator::IngestSinks sinks;
  sinks.record = [&sink](const std::string& topic, wire::SchemaId schema, int64_t log_ns, int64_t pub_ns, const std::string& b) {
    sink(topic, schema, log_ns, pub_ns, b);
  };
  aggregator::IngestRouter router(layout, {}, {}, std::move(sinks));
  for (const auto& in : inputs) {
    if (in.topic.empty()) router.Tick(in.t_ns);
    else router.Handle(in.topic, in.bytes, in.t_ns);
  }
  recorder.Close();
  ASSERT_GE(recorder.segments().size(), 3u);
  ASSERT_EQ(router.summary().malformed, 0u);
}

class Refusion : public testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(testing::TempDir()) / ("refuse_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    field_ = (root_ / "field.yaml").string();
    field::SaveFieldLayout(field_, Layout());
    RecordSession((root_ / "rec").string(), Layout());
    options_.recording = (root_ / "rec").string();
    options_.field_path = field_;
  }
  // Mean position error of a recording's birdseye/track poses of robot against the truth, m.
  static double MeanErrorToTruth(const std::string& dir, const std::string& robot) {
    double sum = 0;
    size_t n = 0;
    std::string why;
    for (const auto& m : record::ReadTopics(record::Segments(dir), {wire::kTopicTrack})) {
      const auto w = wire::DecodeWorldState(m.data, &why);
      for (const auto& t : w->tracks) {
        if (t.robot != robot) continue;
        const Truth p = TruthAt(robot, w->t_ns);
        sum += std::hypot(t.x - p.x, t.y - p.y);
        ++n;
      }
    }
    return n ? sum / n : 0;
  }
  static std::map<std::string, size_t> TopicCounts(const std::string& dir) {
    std::map<std::string, size_t> out;
    for (const auto& s : record::Segments(dir)) {
      const auto c = record::ReadMcap(s);
      for (const auto& m : c.messages) ++out[c.channels.at(m.channel_id).topic];
    }
    return out;
  }
  fs::path root_;
  std::string field_;
  RefuseOptions options_;
};

TEST_F(Refusion, TheRecordedSettingsReproduceTheRecordedTracks) {
  options_.out = (root_ / "same").string();
  RefuseReport report;
  std::string why;
  ASSERT_TRUE(Refuse(options_, &report, &why)) << why;
  EXPECT_EQ(report.frames, 3 * 180u);
  EXPECT_EQ(report.statuses, 1u);
  EXPECT_EQ(report.beliefs, 6u);
  EXPECT_EQ(report.ticks, 180u);
  EXPECT_EQ(report.ingest.malformed, 0u);
  EXPECT_GT(report.ingest.core.handovers, 0u);
  ASSERT_EQ(report.robots.size(), 3u);
  for (const auto& d : report.robots) {
    EXPECT_GT(d.recorded, 150u) << d.robot;
    EXPECT_EQ(d.refused, d.recorded) << d.robot;
    EXPECT_EQ(d.matched, d.recorded) << d.robot;
    EXPECT_LE(d.max_m, 1e-9) << d.robot;
    EXPECT_LE(d.max_yaw_rad, 1e-9) << d.robot;
  }
  // NEW is a recording like the original: the same topics with the same counts (frames,
  // statuses and beliefs again; tracks, world, Foxglove topics, events re-made).
  const auto original = TopicCounts(options_.recording), refused = TopicCounts(options_.out);
  EXPECT_EQ(refused, original);
  // ... and every message equal, byte for byte at the same log time: world states (zone health
  // from receipt times), events, the Foxglove topics, the inputs themselves.
  for (const auto& [topic, n] : original) {
    const auto a = record::ReadTopics(record::Segments(options_.recording), {topic});
    const auto b = record::ReadTopics(record::Segments(options_.out), {topic});
    ASSERT_EQ(a.size(), b.size()) << topic;
    size_t same = 0;
    for (size_t i = 0; i < a.size(); ++i) same += a[i].log_time_ns == b[i].log_time_ns && a[i].data == b[i].data;
    EXPECT_EQ(same, a.size()) << topic;
  }
  EXPECT_GT(original.at(wire::kTopicEvent), 3u);
  EXPECT_EQ(original.at("/robots/r2/pose"), 180u);
  // The recorded tracks follow the truth (the session is what the test says it is).
  EXPECT_LT(MeanErrorToTruth(options_.recording, "r2"), 0.003);
}

TEST_F(Refusion, MuchLargerMeasurementNoiseLagsTheTurningRobot) {
  // A 5 cm floor on the measurement sigma (the detections are exact to 1 mm): the filter
  // trusts its constant-velocity model more, so the circling robot's track lags behind on the
  // inside of the turn, and every track takes longer to settle.
  options_.out = (root_ / "noisy").string();
  options_.core.tracker.min_position_sigma = 0.05;
  RefuseReport report;
  std::string why;
  ASSERT_TRUE(Refuse(options_, &report, &why)) << why;
  for (const auto& d : report.robots) {
    EXPECT_EQ(d.matched, d.recorded) << d.robot << ": the same frames still update the same tracks";
    EXPECT_GT(d.max_m, 1e-3) << d.robot;
  }
  const double recorded = MeanErrorToTruth(options_.recording, "r2"), refused = MeanErrorToTruth(options_.out, "r2");
  EXPECT_GT(refused, 3 * recorded) << "recorded " << recorded << " m, re-fused " << refused << " m";
  EXPECT_GT(report.robots[1].mean_m, 1e-3);
}

TEST_F(Refusion, ARejectingGateDropsMeasurements) {
  // reject_chi2 just above a tiny gate: measurements the constant-velocity prediction misses by
  // more than a fraction of their sigma (r2's turn, every track's first steps) are rejected, so
  // tracks coast away from the recorded ones.
  options_.out = (root_ / "gated").string();
  options_.core.tracker.gate_chi2 = 0.01;
  options_.core.tracker.reject_chi2 = 0.02;
  RefuseReport report;
  std::string why;
  ASSERT_TRUE(Refuse(options_, &report, &why)) << why;
  EXPECT_GT(report.ingest.core.rejected, 0u);
  size_t recorded = 0, refused = 0;
  for (const auto& d : report.robots) recorded += d.recorded, refused += d.refused;
  EXPECT_EQ(refused, recorded) << "a track is still published for every frame that saw the robot";
  double worst = 0;
  for (const auto& d : report.robots) worst = std::max(worst, d.max_m);
  EXPECT_GT(worst, 1e-3);
}

TEST_F(Refusion, TicksAtAGivenRateLeaveTheTracksAsRecorded) {
  // Ticks make world states and tick events, not tracks: at 10 Hz instead of the recorded 30 Hz
  // the birdseye/track poses are still the recorded ones, and there are a third of the ticks.
  options_.out = (root_ / "ten_hz").string();
  options_.rate_hz = 10;
  RefuseReport report;
  std::string why;
  ASSERT_TRUE(Refuse(options_, &report, &why)) << why;
  EXPECT_NEAR(static_cast<double>(report.ticks), 60, 1);
  for (const auto& d : report.robots) {
    EXPECT_EQ(d.matched, d.recorded) << d.robot;
    EXPECT_LE(d.max_m, 1e-9) << d.robot;
  }
  EXPECT_EQ(TopicCounts(options_.out).at(wire::kTopicWorld), report.ticks);
}

// The subcommand as birdseye-log registers and runs it: flags reach the options, bad ones
// exit 2.
TEST_F(Refusion, TheSubcommandTakesTheFusionFlags) {
  auto run = [](std::vector<std::string> args) {
    CLI::App app;
    RefuseCommand command(&app);
    std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
    try {
      app.parse(args);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    return command.parsed() ? command.Run() : -1;
  };
  const std::string out = (root_ / "cli").string();
  EXPECT_EQ(run({"refuse", options_.recording, "--field", field_, "--out", out, "--min-position-sigma", "0.05"}), 0);
  EXPECT_GT(MeanErrorToTruth(out, "r2"), 3 * MeanErrorToTruth(options_.recording, "r2")) << "--min-position-sigma was applied";
  EXPECT_EQ(run({"refuse", options_.recording, "--field", field_, "--out", (root_ / "cli2").string(), "--gate-chi2", "-1"}), 2);
  EXPECT_EQ(run({"refuse", options_.recording, "--field", field_, "--out", out}), 2) << "NEW already holds segments";
  const std::string file = (root_ / "tuned.yaml").string();
  std::ofstream(file) << "min_position_sigma: 0.05\n";
  const std::string out3 = (root_ / "cli3").string();
  EXPECT_EQ(run({"refuse", options_.recording, "--field", field_, "--out", out3, "--tracker-options", file}), 0);
  EXPECT_EQ(TopicCounts(out3), TopicCounts(out));
  EXPECT_DOUBLE_EQ(MeanErrorToTruth(out3, "r2"), MeanErrorToTruth(out, "r2")) << "the file sets what the flag set";
}

TEST_F(Refusion, BadOptionsAreNamed) {
  RefuseReport report;
  std::string why;
  options_.out = options_.recording;
  EXPECT_FALSE(Refuse(options_, &report, &why));
  EXPECT_NE(why.find("--out"), std::string::npos) << why;
  options_.out = (root_ / "x").string();
  options_.core.tracker.accel_sigma = -1;
  EXPECT_FALSE(Refuse(options_, &report, &why));
  EXPECT_EQ(why.rfind("--accel-sigma", 0), 0u) << why;
  options_.core = {};
  options_.recording = (root_ / "nothing").string();
  EXPECT_FALSE(Refuse(options_, &report, &why));
  EXPECT_NE(why.find("no MCAP file"), std::string::npos) << why;
}

}  // namespace
}  // namespace birdseye::logtool
