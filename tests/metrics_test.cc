// The aggregator's Prometheus endpoint with real processes: birdseye-aggregator --metrics on a
// free port (port 0, the bound one read from its log) fed by a birdseye-node on a live simulated
// zone; two scrapes, every line parsed by the exposition format's rules, the node's frame rate
// and counters live, malformed messages counted by reason.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "aggregator/metrics_testing.h"
#include "core/util/clock.h"
#include "core/util/process.h"
#include "tests/shell.h"

namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;
using birdseye::testing_util::ReadFile;
using birdseye::aggregator::HttpRequest;
using birdseye::aggregator::ParsedExposition;
using birdseye::aggregator::ParseExposition;

int Wait(pid_t pid, std::chrono::seconds timeout = std::chrono::seconds(120)) {
  if (const auto status = birdseye::util::WaitFor(pid, timeout)) return *status;
  ADD_FAILURE() << "process " << pid << " still running after " << timeout.count() << " s: killed";
  return birdseye::util::Terminate(pid, std::chrono::milliseconds(1000));
}

// The port the aggregator reports binding for --metrics (its log line "... (port N)"); 0 when it
// has not within timeout.
int BoundMetricsPort(const fs::path& log, std::chrono::seconds timeout) {
  const std::regex re("metrics: GET /metrics on \\S+ \\(port ([0-9]+)\\)");
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    std::smatch m;
    const std::string text = ReadFile(log);
    if (std::regex_search(text, m, re)) return std::stoi(m[1]);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

// One scrape, parsed; fails the test (and returns an empty exposition) when the answer or any
// line of it breaks the format.
ParsedExposition Scrape(int port) {
  std::string why;
  const auto r = HttpRequest(port, "GET", "/metrics", &why);
  EXPECT_TRUE(r) << why;
  if (!r) return {};
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->headers.count("content-type") ? r->headers.at("content-type") : "", "text/plain; version=0.0.4; charset=utf-8");
  const auto p = ParseExposition(r->body, &why);
  EXPECT_TRUE(p) << why << "\n" << r->body;
  if (!p) return {};
  for (const auto& s : p->samples) EXPECT_TRUE(p->types.count(p->FamilyOf(s.name))) << s.name << " has no TYPE";
  return *p;
}

double ValueOr(const ParsedExposition& p, const std::string& name, const std::map<std::string, std::string>& labels) {
  const auto v = p.Value(name, labels);
  EXPECT_TRUE(v) << name << " missing";
  return v.value_or(-1);
}

TEST(MetricsEndToEnd, ANodesFramesShowInTwoScrapesOfTheAggregator) {
  const fs::path dir = fs::path(testing::TempDir()) / "birdseye_metrics_e2e";
  fs::remove_all(dir);
  // The demo writes the world, the field and a calibrated zone (and runs them once, briefly).
  const pid_t demo = birdseye::util::Spawn({Bin("demo", "birdseye-demo"), "--out", dir.string(), "--seconds", "2", "--zones",
                                            "1", "--robots", "2", "--fps", "10", "--base-port", "27960", "--viewer", "off"},
                                           (dir.parent_path() / "birdseye_metrics_demo.log").string());
  ASSERT_EQ(Wait(demo), 0) << ReadFile(dir.parent_path() / "birdseye_metrics_demo.log");
  const int base = 27970;
  const std::string ingest = "tcp://127.0.0.1:" + std::to_string(base);
  const fs::path agg_log = dir / "metrics_aggregator.log";
  const pid_t agg = birdseye::util::Spawn(
      {Bin("aggregator", "birdseye-aggregator"), "--field", (dir / "field.yaml").string(), "--listen", ingest, "--publish",
       "tcp://127.0.0.1:" + std::to_string(base + 1), "--clock", "tcp://127.0.0.1:" + std::to_string(base + 2), "--record",
       (dir / "metrics_rec").string(), "--seconds", "30", "--metrics", "tcp://127.0.0.1:0"},
      agg_log.string());
  const int port = BoundMetricsPort(agg_log, std::chrono::seconds(10));
  ASSERT_GT(port, 0) << ReadFile(agg_log);
  const int64_t start = birdseye::util::WallNs() + 1'000'000'000;
  const pid_t node = birdseye::util::Spawn(
      {Bin("node", "birdseye-node"), "--zone", (dir / "zone1/zone.yaml").string(), "--field", (dir / "field.yaml").string(),
       "--source", "sim:" + (dir / "world.yaml").string() + "?zone=zone1&live=1&start=" + std::to_string(start) + "&frames=80",
       "--aggregator", ingest, "--node-id", "zone1", "--output", "", "--log-level", "warn"},
      (dir / "metrics_node.log").string());

  const ParsedExposition before = Scrape(port);  // before any frame: still well-formed
  EXPECT_EQ(before.Samples("birdseye_build_info").size(), 1u);
  {
    // Malformed messages: one with one part, one on an unknown topic.
    zmq::context_t ctx;
    zmq::socket_t push(ctx, zmq::socket_type::push);
    push.set(zmq::sockopt::linger, 1000);
    push.connect(ingest);
    push.send(zmq::str_buffer("one part only"));
    push.send(zmq::str_buffer("birdseye/nonsense"), zmq::send_flags::sndmore);
    push.send(zmq::str_buffer("x"));
  }
  std::this_thread::sleep_for(std::chrono::seconds(4));
  const ParsedExposition first = Scrape(port);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const ParsedExposition second = Scrape(port);
  const std::map<std::string, std::string> zone1 = {{"node", "zone1"}};
  EXPECT_GT(ValueOr(first, "birdseye_node_frames_per_second", zone1), 0);
  EXPECT_GT(ValueOr(second, "birdseye_node_frames_per_second", zone1), 0);
  EXPECT_EQ(ValueOr(second, "birdseye_node_up", zone1), 1);
  const double frames1 = ValueOr(first, "birdseye_node_frames_received_total", zone1),
               frames2 = ValueOr(second, "birdseye_node_frames_received_total", zone1);
  EXPECT_GT(frames1, 0);
  EXPECT_GE(frames2 - frames1, 10) << "about 20 frames arrive in 2 s at 10 Hz";
  EXPECT_GT(ValueOr(second, "birdseye_messages_received_total", {{"topic", "birdseye/frame"}}),
            ValueOr(first, "birdseye_messages_received_total", {{"topic", "birdseye/frame"}}));
  EXPECT_LT(ValueOr(second, "birdseye_node_last_frame_age_seconds", zone1), 1);
  EXPECT_GT(ValueOr(second, "birdseye_node_capture_to_aggregator_seconds", zone1), 0);
  EXPECT_EQ(ValueOr(second, "birdseye_malformed_messages_total", {{"reason", "bad_parts"}}), 1);
  EXPECT_EQ(ValueOr(second, "birdseye_malformed_messages_total", {{"reason", "unknown_topic"}}), 1);
  EXPECT_GT(ValueOr(second, "birdseye_recording_bytes_total", {}), ValueOr(before, "birdseye_recording_bytes_total", {}));
  EXPECT_GE(ValueOr(second, "birdseye_recording_segments_total", {}), 1);
  // The two robots are the layout's; at least one is tracked by now.
  const auto states = second.Samples("birdseye_robot_state");
  EXPECT_EQ(states.size(), 8u) << "two robots, four states each";
  double confirmed = 0;
  for (const auto& s : states) confirmed += s.labels.at("state") == "confirmed" ? s.value : 0;
  EXPECT_GE(confirmed, 1);

  birdseye::util::Terminate(agg, std::chrono::milliseconds(5000));
  Wait(node);
}

}  // namespace
