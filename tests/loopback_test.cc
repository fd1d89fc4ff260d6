// The whole chain on loopback with real processes: simulated zones -> birdseye-node ->
// birdseye-aggregator -> a subscriber; and its faults: the aggregator restarted under running
// nodes, a node killed, the aggregator killed with SIGKILL while recording, garbage on the socket.
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include "core/util/clock.h"
#include "core/util/process.h"
#include "core/wire/wire.h"
#include "sim/world.h"
#include "tests/shell.h"

namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;
using nlohmann::json;

// Starts a program with its output appended to log (several runs share one log).
pid_t Spawn(const std::vector<std::string>& args, const std::string& log) {
  return birdseye::util::Spawn(args, log, birdseye::util::LogMode::kAppend);
}

// Its exit status; a program still running after timeout is killed and fails the test rather
// than hanging it.
int Wait(pid_t pid, std::chrono::seconds timeout = std::chrono::seconds(120)) {
  if (const auto status = birdseye::util::WaitFor(pid, timeout)) return *status;
  ADD_FAILURE() << "process " << pid << " still running after " << timeout.count() << " s: killed";
  return birdseye::util::Terminate(pid, std::chrono::milliseconds(1000));
}

// Stops a program that runs until told (SIGTERM, then SIGKILL after 5 s).
void Stop(pid_t pid) { birdseye::util::Terminate(pid, std::chrono::milliseconds(5000)); }

// The demo builds the world, registers its zones and runs it: the end-to-end test, and the
// zone files the fault tests reuse.
class Loopback : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "birdseye_loopback";
    fs::remove_all(dir_);
    const pid_t demo = Spawn({Bin("demo", "birdseye-demo"), "--out", dir_.string(), "--seconds", "10", "--zones", "2",
                              "--robots", "2", "--fps", "10", "--base-port", "27555"},
                             (fs::path(testing::TempDir()) / "loopback_demo.log").string());
    demo_status_ = Wait(demo);
  }
  static std::string D(const std::string& p) { return (dir_ / p).string(); }

  // Starts an aggregator on ports base..base+2.
  static pid_t Aggregator(int base, const std::string& record, double seconds) {
    return Spawn({Bin("aggregator", "birdseye-aggregator"), "--field", D("field.yaml"), "--listen",
                  "tcp://127.0.0.1:" + std::to_string(base), "--publish", "tcp://127.0.0.1:" + std::to_string(base + 1),
                  "--clock", "tcp://127.0.0.1:" + std::to_string(base + 2), "--record", record, "--seconds",
                  std::to_string(seconds)},
                 D("fault_aggregator.log"));
  }
  static pid_t Node(int base, const std::string& zone, int64_t start_ns, int frames) {
    return Spawn({Bin("node", "birdseye-node"), "--zone", D(zone + "/zone.yaml"), "--field", D("field.yaml"), "--source",
                  "sim:" + D("world.yaml") + "?zone=" + zone + "&live=1&start=" + std::to_string(start_ns) +
                      "&frames=" + std::to_string(frames),
                  "--aggregator", "tcp://127.0.0.1:" + std::to_string(base), "--node-id", zone, "--output", "", "--decimate", "2",
                  "--log-level", "warn"},
                 D(zone + "/fault_node.log"));
  }
  // World states received on base+1 for `seconds`.
  static std::vector<birdseye::messages::WorldState> Watch(int base, double seconds) {
    zmq::context_t ctx;
    zmq::socket_t sub(ctx, zmq::socket_type::sub);
    sub.set(zmq::sockopt::linger, 0);
    sub.set(zmq::sockopt::subscribe, birdseye::wire::kTopicWorld);
    sub.set(zmq::sockopt::rcvtimeo, 100);
    sub.connect("tcp://127.0.0.1:" + std::to_string(base + 1));
    std::vector<birdseye::messages::WorldState> out;
    const int64_t end = birdseye::util::WallNs() + static_cast<int64_t>(seconds * 1e9);
    std::string why;
    while (birdseye::util::WallNs() < end) {
      zmq::message_t topic, body;
      if (!sub.recv(topic) || !topic.more() || !sub.recv(body)) continue;
      if (auto w = birdseye::wire::DecodeWorldState(body.to_string(), &why)) out.push_back(*w);
    }
    return out;
  }
  static fs::path dir_;
  static int demo_status_;
};
fs::path Loopback::dir_;
int Loopback::demo_status_ = -1;

TEST_F(Loopback, DemoChainPositionsMatchTruthWithOneTrackPerRobot) {
  ASSERT_EQ(demo_status_, 0);
  const json s = json::parse(std::ifstream(D("summary.json")));
  EXPECT_EQ(s["duplicates"], 0);
  EXPECT_EQ(s["tracks_lost_during_run"], 0) << "tracks stay continuous";
  EXPECT_GE(s["handovers"].get<int>(), 1);
  ASSERT_EQ(s["zones"].size(), 2u);
  for (const auto& [zone, z] : s["zones"].items()) EXPECT_GE(z["frames"].get<int>(), 50) << zone;
  int crossings = 0;
  for (const auto& [robot, r] : s["robots"].items()) {
    EXPECT_GE(r["samples"].get<int>(), 30) << robot;
    EXPECT_LT(r["mean_mm"].get<double>(), 2.0) << robot;
    // The aggregator's line_cross events match the true paths' crossings of the finish line
    // (one may fall before the track is confirmed).
    const int expected = r["finish_crossings_truth"].get<int>(), got = r["finish_crossings"].get<int>();
    EXPECT_LE(got, expected) << robot;
    EXPECT_GE(got, expected - 1) << robot;
    crossings += got;
  }
  EXPECT_GE(crossings, 1) << "the demo's robots cross the finish line";
  // r1's beliefs (3 cm / -2 cm off, 5 mm noise) evaluated against the recorded truth.
  const auto& b = s["belief"];
  ASSERT_TRUE(b.is_object()) << s.dump();
  EXPECT_GE(b["poses"].get<int>(), 100);
  EXPECT_NEAR(b["bias_x_mm"].get<double>(), 30.0, 2.0);
  EXPECT_NEAR(b["bias_y_mm"].get<double>(), -20.0, 2.0);
  EXPECT_NEAR(b["ape_mean_mm"].get<double>(), std::hypot(30.0, 20.0), 3.0);
  EXPECT_LE(b["hallucinations"].get<int>(), b["phantoms_sent"].get<int>());
  EXPECT_GE(b["hallucinations"].get<int>(), b["phantoms_sent"].get<int>() * 7 / 10);
  EXPECT_GT(b["oversight_rate"].get<double>(), 0.02);
  EXPECT_LT(b["oversight_rate"].get<double>(), 0.25) << "one robot in ten is missed";
  // The same events are in the log: birdseye-log events lists them.
  const pid_t events = Spawn({Bin("logtool", "birdseye-log"), "events", D("log"), "--kind", "line_cross", "--csv", D("events.csv")},
                             D("events.log"));
  ASSERT_EQ(Wait(events), 0);
  std::ifstream csv(D("events.csv"));
  std::string line;
  int logged = -1;  // the header
  while (std::getline(csv, line)) logged += line.find(",line_cross,") != std::string::npos || logged < 0;
  EXPECT_GE(logged, crossings);
  ASSERT_GE(s["logs"].size(), 1u);
  EXPECT_TRUE(fs::exists(s["logs"][0].get<std::string>()));
}

TEST_F(Loopback, ReplayRepublishesTheRecordedWorldOnTheSameTopics) {
  ASSERT_EQ(demo_status_, 0);
  const int base = 27800;
  const pid_t replay = Spawn({Bin("logtool", "birdseye-log"), "replay", D("log"), "--speed", "4", "--publish",
                              "tcp://127.0.0.1:" + std::to_string(base + 1)},
                             D("replay.log"));
  const auto states = Watch(base, 4.0);
  EXPECT_EQ(Wait(replay), 0);
  ASSERT_GT(states.size(), 50u);
  size_t with_both = 0;
  for (const auto& w : states) with_both += w.tracks.size() == 2;
  EXPECT_GT(with_both, states.size() / 2);
  for (size_t i = 1; i < states.size(); ++i) EXPECT_GE(states[i].t_ns, states[i - 1].t_ns);
}

TEST_F(Loopback, NodesReconnectWhenTheAggregatorRestarts) {
  ASSERT_EQ(demo_status_, 0);
  const int base = 27600;
  const int64_t start = birdseye::util::WallNs() + 3'000'000'000;
  const pid_t node = Node(base, "zone1", start, 110);  // 11 s of frames
  pid_t agg = Aggregator(base, "", 5);
  const auto before = Watch(base, 4.5);
  EXPECT_EQ(Wait(agg), 0);
  agg = Aggregator(base, "", 5);  // the same endpoints, a new process
  const auto after = Watch(base, 4.5);
  Wait(agg);
  EXPECT_EQ(Wait(node), 0) << "the node kept running";
  auto frames_seen = [](const std::vector<birdseye::messages::WorldState>& states) {
    uint64_t frames = 0;
    for (const auto& w : states) {
      for (const auto& z : w.zones) frames = std::max(frames, z.frames);
    }
    return frames;
  };
  EXPECT_GT(frames_seen(before), 5u);
  EXPECT_GT(frames_seen(after), 5u) << "frames reached the restarted aggregator";
}

TEST_F(Loopback, AKilledNodesZoneGoesStaleWithinTwoSecondsOthersUnaffected) {
  ASSERT_EQ(demo_status_, 0);
  const int base = 27650;
  const int64_t start = birdseye::util::WallNs() + 3'000'000'000;
  const pid_t agg = Aggregator(base, "", 14);
  const pid_t n1 = Node(base, "zone1", start, 100), n2 = Node(base, "zone2", start, 100);
  std::this_thread::sleep_for(std::chrono::seconds(6));
  kill(n2, SIGKILL);
  const int64_t killed = birdseye::util::WallNs();
  Wait(n2);
  const auto states = Watch(base, 3.0);
  int64_t stale_at = 0;
  bool zone1_stale = false;
  for (const auto& w : states) {
    for (const auto& z : w.zones) {
      if (z.node_id == "zone2" && z.stale && !stale_at) stale_at = w.t_ns;
      if (z.node_id == "zone1" && z.stale) zone1_stale = true;
    }
  }
  ASSERT_NE(stale_at, 0) << "zone2 never went stale";
  EXPECT_LT((stale_at - killed) * 1e-9, 2.4);
  EXPECT_FALSE(zone1_stale);
  Stop(n1);
  Stop(agg);
}

TEST_F(Loopback, SigkilledAggregatorLeavesAReadableLogLosingUnderOneSecond) {
  ASSERT_EQ(demo_status_, 0);
  if (!fs::exists("tests/js/node_modules/@mcap/core")) GTEST_SKIP() << "@mcap/core not installed";
  const int base = 27700;
  const std::string rec = D("killed_log");
  fs::remove_all(rec);
  const int64_t start = birdseye::util::WallNs() + 2'500'000'000;
  const pid_t agg = Aggregator(base, rec, 30);
  const pid_t node = Node(base, "zone1", start, 80);
  std::this_thread::sleep_for(std::chrono::seconds(7));
  kill(agg, SIGKILL);
  const int64_t killed = birdseye::util::WallNs();
  Wait(agg);
  Stop(node);
  std::vector<fs::path> files;
  for (const auto& f : fs::directory_iterator(rec)) files.push_back(f.path());
  ASSERT_EQ(files.size(), 1u);
  FILE* p = popen(("node tests/js/mcap_check.mjs '" + files[0].string() + "'").c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  pclose(p);
  const json r = json::parse(out);
  EXPECT_TRUE(r["error"].is_null()) << out;
  EXPECT_GT(r["stream"]["messages"].get<int>(), 100) << out;
  EXPECT_GT(r["stream"]["topics"]["birdseye/frame"].get<int>(), 10) << out;
  const double lost_s = (killed - r["stream"]["last_log_time"].get<double>()) * 1e-9;
  EXPECT_LT(lost_s, 1.0) << out;
}

TEST_F(Loopback, GarbageAndTruncatedMessagesAreCountedNotFatal) {
  ASSERT_EQ(demo_status_, 0);
  const int base = 27750;
  const pid_t agg = Aggregator(base, "", 6);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  {
    zmq::context_t ctx;
    zmq::socket_t push(ctx, zmq::socket_type::push);
    push.set(zmq::sockopt::linger, 1000);
    push.connect("tcp://127.0.0.1:" + std::to_string(base));
    birdseye::messages::ZoneFrame f;
    f.node_id = "zoneX";
    f.t_capture_ns = birdseye::util::WallNs();  // within --capture-window of its receipt
    f.detections.resize(3);
    const std::string good = birdseye::wire::Encode(f);
    for (int i = 0; i < 50; ++i) {
      push.send(zmq::str_buffer("birdseye/frame"), zmq::send_flags::sndmore);
      push.send(zmq::buffer(good.substr(0, good.size() / 2)));  // truncated
      push.send(zmq::str_buffer("\xff\xfe garbage without a topic"));  // one part
      push.send(zmq::str_buffer("birdseye/nonsense"), zmq::send_flags::sndmore);
      push.send(zmq::str_buffer("x"));
      push.send(zmq::str_buffer("birdseye/status"), zmq::send_flags::sndmore);
      push.send(zmq::str_buffer("\x08\x96\x01\x12\xff"));  // malformed protobuf
    }
    push.send(zmq::str_buffer("birdseye/frame"), zmq::send_flags::sndmore);
    push.send(zmq::buffer(good));  // and one good frame after all that
  }
  const auto states = Watch(base, 2.0);
  ASSERT_FALSE(states.empty()) << "the aggregator stopped publishing";
  bool saw_good = false;
  for (const auto& z : states.back().zones) saw_good |= z.node_id == "zoneX" && z.frames == 1;
  EXPECT_TRUE(saw_good);
  EXPECT_EQ(Wait(agg), 0) << "no crash";
  std::ifstream log(D("fault_aggregator.log"));
  std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("dropped a malformed message"), std::string::npos);
  EXPECT_NE(text.find("200 malformed"), std::string::npos) << text.substr(text.size() > 2000 ? text.size() - 2000 : 0);
}

}  // namespace

// The belief channel end to end: two zones run live, a robot's program sends its belief (the
// simulated truth shifted 5 cm in x) and the objects it believes it sees (the other robot 2 cm
// off, and a phantom every tenth belief) through birdseye-belief; the aggregator logs them beside
// the ground truth; birdseye-eval selfloc --log reports the 5 cm and the phantoms.
TEST_F(Loopback, BeliefsAreLoggedBesideTheTruthAndEvaluated) {
  ASSERT_EQ(demo_status_, 0);
  const int base = 27850;
  const std::string rec = D("belief_log"), out = D("belief_eval");
  fs::remove_all(rec);
  fs::remove_all(out);
  const int64_t start = birdseye::util::WallNs() + 2'000'000'000;
  const int frames = 40;  // 4 s at 10 fps
  const pid_t agg = Aggregator(base, rec, 9);
  const pid_t n1 = Node(base, "zone1", start, frames), n2 = Node(base, "zone2", start, frames);
  const auto world = birdseye::sim::MakeWorld(birdseye::sim::LoadWorldOptions(D("world.yaml")));
  std::ofstream traj(D("belief_r1.tum")), objects(D("objects_r1.csv"));
  traj.precision(17);
  objects.precision(17);
  int phantoms = 0;
  for (int k = 0; k < 80; ++k) {  // 20 Hz over the 4 s
    const double tau = 0.05 * k, t = start * 1e-9 + tau;
    const auto robots = birdseye::sim::WorldRobotsAt(world, tau);
    const auto& r1 = robots.at(0);
    const auto& r2 = robots.at(1);
    ASSERT_EQ(r1.name, "r1");
    traj << t << " " << r1.x + 0.05 << " " << r1.y << " 0 0 0 " << std::sin(r1.yaw / 2) << " " << std::cos(r1.yaw / 2) << "\n";
    objects << t << ",r2," << r2.x + 0.02 << "," << r2.y << "\n";
    if (k % 10 == 5) {
      objects << t << ",ball,-5,-5\n";
      ++phantoms;
    }
  }
  traj.close();
  objects.close();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const pid_t sender = Spawn({Bin("aggregator", "birdseye-belief"), "--aggregator", "tcp://127.0.0.1:" + std::to_string(base),
                              "--robot", "r1", "--trajectory", D("belief_r1.tum"), "--objects", D("objects_r1.csv")},
                             D("belief_sender.log"));
  EXPECT_EQ(Wait(sender), 0);
  EXPECT_EQ(Wait(n1), 0);
  EXPECT_EQ(Wait(n2), 0);
  EXPECT_EQ(Wait(agg), 0);
  const pid_t eval = Spawn({Bin("eval", "birdseye-eval"), "selfloc", "--log", rec, "--out", out}, D("belief_eval.log"));
  ASSERT_EQ(Wait(eval), 0) << std::ifstream(D("belief_eval.log")).rdbuf();
  // selfloc.csv: robot,poses,unmatched,pos_rmse_m,pos_std_m,pos_mean_m,...,bias_x_m,bias_y_m
  std::ifstream csv(out + "/selfloc.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  std::vector<std::string> c;
  std::stringstream rs(row);
  for (std::string cell; std::getline(rs, cell, ',');) c.push_back(cell);
  ASSERT_EQ(c.size(), 14u) << row;
  EXPECT_EQ(c[0], "r1");
  EXPECT_GE(std::stoi(c[1]), 30) << "belief poses matched to truth";
  EXPECT_NEAR(std::stod(c[5]), 0.050, 0.002) << "APE mean";
  EXPECT_LT(std::stod(c[4]), 0.002) << "APE std";
  EXPECT_NEAR(std::stod(c[12]), 0.050, 0.002) << "bias x";
  EXPECT_NEAR(std::stod(c[13]), 0.0, 0.002) << "bias y";
  // objects.csv: robot,beliefs,believed,true,matched,hallucinations,hallucination_rate,oversights,...
  std::ifstream ocsv(out + "/objects.csv");
  std::getline(ocsv, header);
  std::getline(ocsv, row);
  c.clear();
  std::stringstream os(row);
  for (std::string cell; std::getline(os, cell, ',');) c.push_back(cell);
  ASSERT_GE(c.size(), 10u) << row;
  const int matched = std::stoi(c[4]), hallucinations = std::stoi(c[5]), believed = std::stoi(c[2]);
  EXPECT_GE(matched, 30);
  // Every phantom within the recording is a hallucination and nothing else is: believed r2s
  // while birdseye did not see r2 are unverifiable, not hallucinations.
  EXPECT_GE(hallucinations, phantoms - 2);
  EXPECT_LE(hallucinations, phantoms);
  EXPECT_EQ(believed - matched, hallucinations);
  EXPECT_EQ(std::stoi(c[7]), 0) << "no oversights: r1 reports r2 whenever birdseye sees it";
  EXPECT_NEAR(std::stod(c[9]), 0.02, 0.003) << "matched objects are 2 cm off";
  EXPECT_TRUE(fs::exists(out + "/selfloc_r1.png"));
  EXPECT_TRUE(fs::exists(out + "/selfloc_errors.png"));
}
