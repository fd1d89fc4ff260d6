// birdseye-fleet status against real processes: an aggregator and two simulated nodes on
// loopback. Both listed and all well (exit 0, the same build as the aggregator); one node killed
// -> after the stale time exit 1 naming it stale on its line, the other still ok; --watch keeps
// redrawing and exits 0 on Ctrl-C even then; no aggregator -> exit 2 naming the endpoint; bad
// options -> exit 2 naming the option.
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/field/field_layout.h"
#include "core/util/clock.h"
#include "core/util/process.h"
#include "core/vision/zone.h"
#include "sim/world.h"
#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;
using testing_util::Outcome;
using testing_util::Shell;

constexpr int kBase = 28450;  // ingest; publish kBase + 1, clock kBase + 2

std::string Port(int port) { return "tcp://127.0.0.1:" + std::to_string(port); }
std::string Fleet() { return Bin("fleet", "birdseye-fleet"); }

// The lines of text that start with prefix.
std::vector<std::string> LinesStarting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0) out.push_back(line);
  }
  return out;
}

// A two-zone world whose zone files hold the simulator's true mounting (no registration: what
// is tested is the fleet's view, not the calibration).
class FleetStatus : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "birdseye_fleet";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    sim::WorldOptions wo;
    wo.zones_x = 2;
    wo.zones_y = 1;
    wo.width = 640;
    wo.height = 360;
    wo.robots = 1;
    wo.fps = 5;
    wo.render.supersample = 1;
    const sim::World world = sim::MakeWorld(wo);
    sim::SaveWorldOptions(D("world.yaml"), wo);
    field::SaveFieldLayout(D("field.yaml"), world.layout);
    for (const auto& cam : world.cameras) {
      vision::Zone z;
      z.name = cam.name;
      z.camera = cam.camera;
      z.polygon_from_camera = cam.polygon_from_camera;
      z.calibration_id = vision::CalibrationId(z);
      vision::SaveZone(D(cam.name + ".yaml"), z);
    }
  }
  static std::string D(const std::string& p) { return (dir_ / p).string(); }
  static pid_t Node(const std::string& zone, int64_t start_ns) {
    return util::Spawn({Bin("node", "birdseye-node"), "--zone", D(zone + ".yaml"), "--field", D("field.yaml"), "--source",
                        "sim:" + D("world.yaml") + "?zone=" + zone + "&live=1&start=" + std::to_string(start_ns) + "&frames=400",
                        "--aggregator", Port(kBase), "--node-id", zone, "--output", "", "--decimate", "2", "--log-level", "warn"},
                       D(zone + ".log"));
  }
  static fs::path dir_;
};
fs::path FleetStatus::dir_;

TEST_F(FleetStatus, BothNodesOkThenAKilledNodeIsStaleThenNoAggregatorIsUnreachable) {
  const pid_t agg = util::Spawn({Bin("aggregator", "birdseye-aggregator"), "--field", D("field.yaml"), "--listen", Port(kBase),
                                 "--publish", Port(kBase + 1), "--clock", Port(kBase + 2), "--record", "", "--seconds", "90",
                                 "--log-level", "warn"},
                                D("aggregator.log"));
  const int64_t start = util::WallNs() + 1'500'000'000;
  const pid_t zone1 = Node("zone1", start), zone2 = Node("zone2", start);
  const std::string status = Fleet() + " status --aggregator " + Port(kBase + 1);

  // Until both nodes deliver frames (their cameras report no_frames before), then exit 0.
  Outcome ok;
  const int64_t give_up = util::MonotonicNs() + 40'000'000'000;
  do {
    ok = Shell(status + " --listen 3");
  } while (ok.status != 0 && util::MonotonicNs() < give_up);
  ASSERT_EQ(ok.status, 0) << ok.output;
  const auto header = LinesStarting(ok.output, "aggregator " + Port(kBase + 1) + ": birdseye-aggregator ");
  ASSERT_EQ(header.size(), 1u) << ok.output;
  for (const char* zone : {"zone1", "zone2"}) {
    const auto line = LinesStarting(ok.output, std::string(zone) + " ");
    ASSERT_EQ(line.size(), 1u) << ok.output;
    EXPECT_EQ(line[0].substr(line[0].size() - 3), " ok") << line[0];
  }
  EXPECT_NE(ok.output.find("verdict: 2 nodes, all OK"), std::string::npos) << ok.output;

  // --json: the same, for monitoring; the nodes are the aggregator's build.
  const Outcome json_run = Shell("(" + status + " --listen 3 --json 2>/dev/null)");  // stdout only
  ASSERT_EQ(json_run.status, 0) << json_run.output;
  const auto j = nlohmann::json::parse(json_run.output);
  ASSERT_EQ(j["nodes"].size(), 2u) << j.dump();
  EXPECT_EQ(j["verdict"]["exit"], 0);
  const std::string aggregator_version = j["aggregator"]["version"];
  for (const auto& n : j["nodes"]) {
    EXPECT_EQ(n["ok"], true) << n.dump();
    EXPECT_EQ(n["camera_state"], "ok");
    EXPECT_GT(n["fps"].get<double>(), 2.0) << n.dump();
    const std::string v = n["version"];
    ASSERT_EQ(v.rfind("birdseye-node ", 0), 0u) << v;
    EXPECT_EQ(v.substr(v.find(' ')), aggregator_version.substr(aggregator_version.find(' '))) << "the same build";
  }

  // zone2 dies: after the stale time it is named stale on its own line; zone1 stays ok.
  kill(zone2, SIGKILL);
  util::WaitFor(zone2, std::chrono::seconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));
  const Outcome stale = Shell(status + " --listen 3");
  EXPECT_EQ(stale.status, 1) << stale.output;
  const auto z2 = LinesStarting(stale.output, "zone2 ");
  ASSERT_EQ(z2.size(), 1u) << stale.output;
  EXPECT_NE(z2[0].find("stale: "), std::string::npos) << z2[0];
  const auto z1 = LinesStarting(stale.output, "zone1 ");
  ASSERT_EQ(z1.size(), 1u) << stale.output;
  EXPECT_EQ(z1[0].substr(z1[0].size() - 3), " ok") << z1[0];
  EXPECT_NE(stale.output.find("verdict: 1 of 2 nodes bad: zone2"), std::string::npos) << stale.output;

  // --watch with a bad node: redraws and never exits 1; Ctrl-C ends it with 0.
  const pid_t watch = util::Spawn({Fleet(), "status", "--aggregator", Port(kBase + 1), "--watch", "--listen", "1", "--interval", "0.5"},
                                  D("watch.log"));
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  kill(watch, SIGINT);
  const auto watched = util::WaitFor(watch, std::chrono::seconds(5));
  ASSERT_TRUE(watched) << "--watch did not stop on SIGINT";
  EXPECT_EQ(*watched, 0);
  std::stringstream log;
  log << std::ifstream(D("watch.log")).rdbuf();
  EXPECT_GE(LinesStarting(log.str(), "verdict: 1 of 2 nodes bad: zone2").size(), 3u) << log.str();

  util::Terminate(zone1, std::chrono::milliseconds(5000));
  util::Terminate(agg, std::chrono::milliseconds(5000));
  const Outcome gone = Shell(status + " --listen 1");
  EXPECT_EQ(gone.status, 2) << gone.output;
  EXPECT_NE(gone.output.find("birdseye-fleet: error: nothing heard from " + Port(kBase + 1)), std::string::npos) << gone.output;
}

TEST(FleetOptions, NoAggregatorOrBadOptionsExitTwo) {
  const Outcome none = Shell(Fleet() + " status --aggregator " + Port(kBase + 40) + " --listen 0.5");
  EXPECT_EQ(none.status, 2) << none.output;
  EXPECT_NE(none.output.find("nothing heard from " + Port(kBase + 40)), std::string::npos) << none.output;
  const Outcome json = Shell("(" + Fleet() + " status --aggregator " + Port(kBase + 40) + " --listen 0.5 --json 2>/dev/null)");
  EXPECT_EQ(json.status, 2);
  EXPECT_EQ(nlohmann::json::parse(json.output)["verdict"]["exit"], 2) << json.output;
  for (const auto& [args, needle] : std::vector<std::pair<std::string, std::string>>{
           {"status --listen 0", "--listen"},
           {"status --interval -1", "--interval"},
           {"status --moved-threshold 0", "--moved-threshold"},
           {"status --stale-after nan", "--stale-after"},
           {"status --aggregator nonsense", "--aggregator"},
           {"status --bogus", "--bogus"},
           {"", "subcommand"}}) {
    const Outcome o = Shell(Fleet() + " " + args);
    EXPECT_EQ(o.status, 2) << args << ": " << o.output;
    EXPECT_NE(o.output.find("birdseye-fleet: error: "), std::string::npos) << args << ": " << o.output;
    EXPECT_NE(o.output.find(needle), std::string::npos) << args << ": " << o.output;
  }
}

}  // namespace
}  // namespace birdseye
