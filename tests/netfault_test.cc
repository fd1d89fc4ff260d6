// The network fault test: two simulated zone nodes in one network namespace, the aggregator in
// another, a veth pair between. 5 % of the IP packets arriving on either end are dropped by a
// classic BPF program on the veth's ingress (tc clsact, direct action: the kernel here has no
// netem), and birdseye-netfault-proxy, beside the aggregator, delays every chunk of the ingest
// and clock connections by 50 +- 20 ms each way. For a minute of real time the recording must
// show every robot's track continuous (its one track confirmed or coasting in every world state,
// its last detection never older than kMaxGapS, no track_lost), no phantom, positions within a
// bound of the simulator's truth, and the nodes' clock offsets (one real clock: truth 0, the
// proxy is symmetric) within the issue's 2 ms once the estimate has settled. Skips where namespaces or tc's BPF are
// not permitted (not root, no ip/tc, a kernel without them).
//
// BIRDSEYE_NETFAULT_SECONDS, _LOSS (percent) and _JITTER (ms) change the run, and
// BIRDSEYE_NETFAULT_NODE_ARGS adds flags to the nodes (tests/netfault/run.sh); the figures are
// printed either way.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/field/field_layout.h"
#include "core/record/log_reader.h"
#include "core/util/clock.h"
#include "core/util/process.h"
#include "core/vision/zone.h"
#include "core/wire/wire.h"
#include "demo/scoring.h"
#include "sim/world.h"
#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;
using testing_util::Shell;

constexpr double kWarmUpS = 20;   // the clock estimate's settling time allowed (clock_estimator_test: < 15 s)
// The oldest a held track's last detection may be, s: a segment lost twice in a row stalls its
// connection 0.6 s (TCP's 200 ms minimum timeout, doubled), three times 1.4 s; the aggregator
// loses a track after 2 s.
constexpr double kMaxGapS = 1.5;
// The issue's bound on the clock offset's error, ms, which every status after kWarmUpS must
// hold. At 20 pings a second (1200 in the 60 s window) three runs gave worst 0.60, 1.29 and
// 1.43 ms; at 8 a second (480) five gave up to 2.11 ms. The estimate alone, with independent
// uniform jitter, stays within 1.2 ms (clock_estimator_test).
constexpr double kClockBoundMs = 2.0;

double EnvOr(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atof(v) : fallback;
}

std::string Bin(const std::string& sub, const std::string& name) { return fs::absolute(testing_util::Bin(sub, name)).string(); }

std::string FindIp() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (access(p, X_OK) == 0) return p;
  }
  return "";
}

// The classic BPF program (tc's bytecode form) that returns TC_ACT_SHOT (2) for a fraction of
// the packets and TC_ACT_OK (0) otherwise: A = a random u32 (the SKF_AD_RANDOM ancillary
// load), drop when A < fraction * 2^32.
std::string LossBytecode(double fraction) {
  const auto threshold = static_cast<unsigned long long>(std::llround(fraction * 4294967296.0));
  return "4,32 0 0 4294963256,53 1 0 " + std::to_string(std::min(threshold, 4294967295ull)) + ",6 0 0 2,6 0 0 0";
}

// Two namespaces joined by a veth pair with BPF loss on both ingresses; the processes started in
// them are stopped and the namespaces deleted when it goes, also when the test fails.
class NetPair {
 public:
  static constexpr const char* kNodeAddress = "10.213.0.1";        // in ns_a (the nodes')
  static constexpr const char* kAggregatorAddress = "10.213.0.2";  // in ns_b (the aggregator's)

  NetPair() : ip_(FindIp()) {
    const std::string id = std::to_string(getpid());
    ns_a_ = "birdseye-nf-a-" + id;
    ns_b_ = "birdseye-nf-b-" + id;
    veth_a_ = "nfa" + id;
    veth_b_ = "nfb" + id;
  }
  ~NetPair() {
    for (auto it = pids_.rbegin(); it != pids_.rend(); ++it) {
      try {
        util::Terminate(*it, std::chrono::milliseconds(3000));
      } catch (const std::exception&) {
        // Already reaped by the test.
      }
    }
    if (made_a_) Shell(ip_ + " netns del " + ns_a_);
    if (made_b_) Shell(ip_ + " netns del " + ns_b_);
  }

  // Makes the namespaces, the link and the loss; false with the reason when this machine does
  // not permit it (the test then skips).
  bool Up(double loss_fraction, std::string* why) {
    if (geteuid() != 0) return *why = "not root: network namespaces need CAP_SYS_ADMIN", false;
    if (ip_.empty()) return *why = "no ip (iproute2) found", false;
    auto run = [&](const std::string& command) {
      const auto r = Shell(command);
      if (r.status != 0) *why = command + ": " + r.output;
      return r.status == 0;
    };
    if (!run(ip_ + " netns add " + ns_a_)) return false;
    made_a_ = true;
    if (!run(ip_ + " netns add " + ns_b_)) return false;
    made_b_ = true;
    const std::string a = ip_ + " -n " + ns_a_, b = ip_ + " -n " + ns_b_;
    if (!run(a + " link add " + veth_a_ + " type veth peer name " + veth_b_ + " netns " + ns_b_) ||
        !run(a + " addr add " + kNodeAddress + "/30 dev " + veth_a_) || !run(b + " addr add " + kAggregatorAddress + "/30 dev " + veth_b_) ||
        !run(a + " link set " + veth_a_ + " up") || !run(b + " link set " + veth_b_ + " up") || !run(a + " link set lo up") ||
        !run(b + " link set lo up")) {
      return false;
    }
    if (loss_fraction <= 0) return true;
    for (const auto& [ns, dev] : {std::pair{ns_a_, veth_a_}, std::pair{ns_b_, veth_b_}}) {
      const std::string tc = ip_ + " netns exec " + ns + " tc ";
      if (!run(tc + "qdisc add dev " + dev + " clsact") ||
          !run(tc + "filter add dev " + dev + " ingress protocol ip bpf da bytecode '" + LossBytecode(loss_fraction) + "'")) {
        return false;
      }
    }
    return true;
  }

  // Starts args in namespace ns (the program keeps the pid: ip netns exec execs it).
  pid_t Spawn(const std::string& ns, std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), {ip_, "netns", "exec", ns});
    const pid_t pid = util::Spawn(args, log);
    pids_.push_back(pid);
    return pid;
  }
  // Waits for a spawned process (up to timeout, then stops it); its exit status.
  int Wait(pid_t pid, std::chrono::seconds timeout) {
    std::optional<int> status = util::WaitFor(pid, timeout);
    if (!status) status = util::Terminate(pid, std::chrono::milliseconds(3000));
    pids_.erase(std::remove(pids_.begin(), pids_.end(), pid), pids_.end());
    return *status;
  }
  // Packets the BPF program dropped on both ends, and the packets seen there.
  std::pair<uint64_t, uint64_t> Drops() const {
    uint64_t dropped = 0, seen = 0;
    for (const auto& [ns, dev] : {std::pair{ns_a_, veth_a_}, std::pair{ns_b_, veth_b_}}) {
      const std::string text = Shell(ip_ + " netns exec " + ns + " tc -s qdisc show dev " + dev).output;
      // "qdisc clsact ffff: ...\n Sent B bytes P pkt (dropped D, ...": P counts the dropped too.
      std::smatch m;
      if (std::regex_search(text, m, std::regex(R"(qdisc clsact[^\n]*\n\s*Sent \d+ bytes (\d+) pkt \(dropped (\d+))"))) {
        seen += std::stoull(m[1]);
        dropped += std::stoull(m[2]);
      }
    }
    return {dropped, seen};
  }
  const std::string& ns_a() const { return ns_a_; }
  const std::string& ns_b() const { return ns_b_; }

 private:
  std::string ip_, ns_a_, ns_b_, veth_a_, veth_b_;
  bool made_a_ = false, made_b_ = false;
  std::vector<pid_t> pids_;
};

struct Percentiles {
  double min = 0, median = 0, max = 0, max_abs = 0;
};
Percentiles Spread(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  p.min = v.front();
  p.max = v.back();
  p.median = v[v.size() / 2];
  p.max_abs = std::max(std::abs(p.min), std::abs(p.max));
  return p;
}

TEST(NetFault, TracksContinuousAndClockOffsetBoundedUnderLossAndJitter) {
  const double seconds = EnvOr("BIRDSEYE_NETFAULT_SECONDS", 60), loss_pct = EnvOr("BIRDSEYE_NETFAULT_LOSS", 5),
               jitter_ms = EnvOr("BIRDSEYE_NETFAULT_JITTER", 20), delay_ms = 50;
  NetPair net;
  std::string why;
  if (!net.Up(loss_pct / 100, &why)) GTEST_SKIP() << "network namespaces or tc bpf not permitted here: " << why;

  const fs::path dir = fs::path(testing::TempDir()) / ("birdseye_netfault_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto D = [&dir](const std::string& p) { return (dir / p).string(); };
  // Two zones, two robots; the zone files hold the true mounting (what is tested is the network,
  // not the calibration).
  sim::WorldOptions wo;
  wo.zones_x = 2;
  wo.zones_y = 1;
  wo.width = 640;
  wo.height = 360;
  wo.robots = 2;
  wo.fps = 10;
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

  // The aggregator on the loopback of its namespace, the proxy on its veth address.
  const std::string agg_host = "tcp://127.0.0.1:", proxy_host = std::string("tcp://") + NetPair::kAggregatorAddress + ":";
  const double lead_s = 3, tail_s = 2;
  const int64_t start_ns = util::WallNs() + static_cast<int64_t>(lead_s * 1e9);
  const pid_t proxy = net.Spawn(net.ns_b(),
                                {Bin("tests", "birdseye-netfault-proxy"), "--forward",
                                 std::string(NetPair::kAggregatorAddress) + ":5555=127.0.0.1:5555", "--forward",
                                 std::string(NetPair::kAggregatorAddress) + ":5557=127.0.0.1:5557", "--delay",
                                 std::to_string(delay_ms), "--jitter", std::to_string(jitter_ms), "--seed", "12"},
                                D("proxy.log"));
  const pid_t agg = net.Spawn(net.ns_b(),
                              {Bin("aggregator", "birdseye-aggregator"), "--field", D("field.yaml"), "--listen", agg_host + "5555",
                               "--publish", agg_host + "5556", "--clock", agg_host + "5557", "--record", D("log"), "--seconds",
                               std::to_string(lead_s + seconds + tail_s), "--log-level", "warn"},
                              D("aggregator.log"));
  std::vector<pid_t> nodes;
  for (const auto& cam : world.cameras) {
    std::vector<std::string> args = {Bin("node", "birdseye-node"), "--zone", D(cam.name + ".yaml"), "--field", D("field.yaml"),
                                     "--source",
                                     "sim:" + D("world.yaml") + "?zone=" + cam.name + "&live=1&start=" + std::to_string(start_ns) +
                                         "&frames=" + std::to_string(static_cast<int>(seconds * wo.fps)),
                                     "--realtime", "--aggregator", proxy_host + "5555", "--node-id", cam.name, "--output", "",
                                     "--decimate", "2", "--log-level", "warn"};
    std::istringstream extra(std::getenv("BIRDSEYE_NETFAULT_NODE_ARGS") ? std::getenv("BIRDSEYE_NETFAULT_NODE_ARGS") : "");
    for (std::string a; extra >> a;) args.push_back(a);
    nodes.push_back(net.Spawn(net.ns_a(), args, D(cam.name + ".log")));
  }
  const auto wait_s = std::chrono::seconds(static_cast<int>(lead_s + seconds + tail_s + 30));
  for (pid_t n : nodes) EXPECT_EQ(net.Wait(n, wait_s), 0) << "node log: " << std::ifstream(D("zone1.log")).rdbuf();
  EXPECT_EQ(net.Wait(agg, wait_s), 0) << std::ifstream(D("aggregator.log")).rdbuf();
  const auto [dropped, packets] = net.Drops();
  net.Wait(proxy, std::chrono::seconds(0));

  // What the aggregator recorded.
  const auto messages = record::ReadTopics(record::Segments(D("log")), {wire::kTopicTrack, wire::kTopicWorld, wire::kTopicEvent,
                                                                       wire::kTopicStatus});
  demo::RunScorer scorer([&world](double tau_s) { return sim::WorldRobotsAt(world, tau_s); }, start_ns, seconds, wo.robots);
  const std::set<std::string> robots = {"r1", "r2"};
  const int64_t judged_from = start_ns + 2'000'000'000;  // tracks confirm within the first frames
  const int64_t end_ns = start_ns + static_cast<int64_t>(seconds * 1e9);
  std::map<std::string, double> worst_gap_s;
  std::map<std::string, std::vector<double>> offsets_ms;
  size_t judged_states = 0, states_missing_a_robot = 0, coasting_states = 0, phantom_tracks = 0, statuses = 0;
  std::string why_decode;
  for (const auto& m : messages) {
    if (m.topic == wire::kTopicTrack) {
      if (auto w = wire::DecodeWorldState(m.data, &why_decode)) scorer.OnTracks(*w);
    } else if (m.topic == wire::kTopicEvent) {
      if (auto e = wire::DecodeEvent(m.data, &why_decode)) scorer.OnEvent(*e);
    } else if (m.topic == wire::kTopicStatus) {
      const auto s = wire::DecodeNodeStatus(m.data, &why_decode);
      if (!s || s->t_sent_ns < start_ns + static_cast<int64_t>((kWarmUpS - lead_s) * 1e9)) continue;
      ++statuses;
      offsets_ms[s->node_id].push_back(s->clock_offset_ns * 1e-6);
    } else if (m.topic == wire::kTopicWorld) {
      const auto w = wire::DecodeWorldState(m.data, &why_decode);
      if (!w) continue;
      scorer.OnWorld(*w);
      if (w->t_ns < judged_from || w->t_ns > end_ns) continue;
      ++judged_states;
      std::set<std::string> held;
      for (const auto& t : w->tracks) {
        if (!robots.count(t.robot)) ++phantom_tracks;
        // Coasting (no detection for 0.3 s: a frame held up by a retransmission) still holds the
        // track; lost or a new tentative one would not.
        const bool coasting = t.state == messages::TrackState::kCoasting;
        if (t.state != messages::TrackState::kConfirmed && !coasting) continue;
        held.insert(t.robot);
        coasting_states += coasting;
        worst_gap_s[t.robot] = std::max(worst_gap_s[t.robot], (w->t_ns - t.last_seen_ns) * 1e-9);
      }
      states_missing_a_robot += held.size() < robots.size();
    }
  }
  const demo::RunScore score = scorer.Score({"r1", "r2"}, world.layout.lines.at(0));

  std::printf("netfault: %.0f s, %.1f %% loss (BPF dropped %llu of %llu packets on the veth), %.0f +- %.0f ms each way\n", seconds,
              loss_pct, static_cast<unsigned long long>(dropped), static_cast<unsigned long long>(packets), delay_ms, jitter_ms);
  std::string proxy_line;
  {
    std::ifstream in(D("proxy.log"));
    for (std::string line; std::getline(in, line);) proxy_line = line;
  }
  std::printf("  %s\n", proxy_line.c_str());
  std::printf("  world states judged %zu, missing a robot %zu, robot tracks coasting %zu, phantom tracks %zu, duplicates %llu, "
              "tracks lost %llu\n",
              judged_states, states_missing_a_robot, coasting_states, phantom_tracks, static_cast<unsigned long long>(score.duplicate_states),
              static_cast<unsigned long long>(score.tracks_lost_during_run));
  for (const auto& r : score.robots) {
    std::printf("  %s: %zu track updates, error mean %.2f mm, p95 %.2f mm, max %.2f mm; oldest detection %.3f s\n", r.robot.c_str(),
                r.samples, r.mean_mm, r.p95_mm, r.max_mm, worst_gap_s[r.robot]);
  }
  for (const auto& [node, v] : offsets_ms) {
    const Percentiles p = Spread(v);
    const auto beyond = std::count_if(v.begin(), v.end(), [](double ms) { return std::abs(ms) > kClockBoundMs; });
    std::printf("  %s clock offset after %.0f s: %zu statuses, min %+.3f ms, median %+.3f ms, max %+.3f ms (truth 0), %ld beyond %.0f ms\n",
                node.c_str(), kWarmUpS, v.size(), p.min, p.median, p.max, static_cast<long>(beyond), kClockBoundMs);
  }

  EXPECT_GT(dropped, 0u) << "the BPF program dropped nothing";
  if (packets > 1000) {
    EXPECT_NEAR(100.0 * dropped / packets, loss_pct, std::max(1.5, loss_pct / 2)) << "of " << packets << " packets";
  }
  EXPECT_GT(judged_states, static_cast<size_t>(20 * (seconds - 3))) << "world states at ~30 Hz";
  EXPECT_EQ(states_missing_a_robot, 0u) << "every robot's track is continuous";
  EXPECT_EQ(phantom_tracks, 0u);
  EXPECT_EQ(score.duplicate_states, 0u);
  EXPECT_EQ(score.tracks_lost_during_run, 0u);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(proxy_line, m, std::regex(R"((\d+) chunks, \d+ bytes, mean added delay ([\d.]+) ms)"))) << proxy_line;
  EXPECT_GT(std::stoi(m[1]), static_cast<int>(40 * seconds)) << "frames, statuses and pings went through the proxy";
  EXPECT_NEAR(std::stod(m[2]), delay_ms, 3.0);
  for (const auto& r : score.robots) {
    EXPECT_GT(r.samples, static_cast<size_t>(5 * seconds)) << r.robot;
    // A frame that arrived late (a retransmission; put in order by the tracker's reorder
    // window) gets the state of its own capture instant (Tracker::StateAt). Three runs: mean
    // 0.76-1.09 mm, p95 1.60-2.21 mm, max 2.3-7.2 mm (before, the newest state went out under
    // the late instant: 0.2-0.6 m off).
    EXPECT_LT(r.mean_mm, 3.0) << r.robot;
    EXPECT_LT(r.p95_mm, 5.0) << r.robot;
    EXPECT_LT(r.max_mm, 25.0) << r.robot;
    EXPECT_LE(worst_gap_s[r.robot], kMaxGapS) << r.robot;
  }
  ASSERT_EQ(offsets_ms.size(), 2u) << "statuses of both nodes";
  for (const auto& [node, v] : offsets_ms) {
    EXPECT_GE(v.size(), static_cast<size_t>((seconds + lead_s - kWarmUpS) * 0.8)) << node;
    EXPECT_LE(Spread(v).max_abs, kClockBoundMs) << node;
  }
  EXPECT_GT(statuses, 0u);
}

}  // namespace
}  // namespace birdseye
