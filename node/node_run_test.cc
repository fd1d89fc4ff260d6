// The node's options' checks and start-up errors (node_run_sim_test runs a simulated zone
// through Run()).
#include "node/node_run.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace birdseye::node {
namespace {

namespace fs = std::filesystem;

NodeOptions Good() {
  NodeOptions o;
  o.zone_path = "zone.yaml";
  o.field_path = "field.yaml";
  o.source = "images:frames";
  return o;
}

std::string WhyNot(const NodeOptions& o) {
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  return why;
}

TEST(NodeOptions, WithoutZoneAndFieldTheSiteNeedsTheAggregatorAndANodeId) {
  NodeOptions o = Good();
  o.zone_path = o.field_path = "";
  EXPECT_FALSE(UsesSite(o)) << "no --aggregator to fetch it from";
  EXPECT_EQ(WhyNot(o).rfind("--zone: ", 0), 0u) << "no --aggregator to fetch it from";
  o.aggregator = "tcp://agg:5555";
  EXPECT_TRUE(UsesSite(o));
  EXPECT_EQ(WhyNot(o).rfind("--node-id: ", 0), 0u);
  o.node_id = "zone3";
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  EXPECT_EQ(MakeSiteClientOptions(o).endpoint, "tcp://agg:5558");
  EXPECT_EQ(MakeSiteClientOptions(o).node_id, "zone3");
  o.site_poll_s = 0;
  EXPECT_EQ(WhyNot(o).rfind("--site-poll: ", 0), 0u);
  o.site_poll_s = 1;
  o.site_endpoint = "agg";
  EXPECT_EQ(WhyNot(o).rfind("--site-endpoint: ", 0), 0u);
  o = Good();
  o.field_path = "";
  EXPECT_EQ(WhyNot(o).rfind("--field: ", 0), 0u) << "--zone alone";
  EXPECT_FALSE(UsesSite(o));
}

TEST(NodeOptions, CheckNamesTheFlagAndItsRange) {
  std::string why;
  EXPECT_TRUE(Good().Check(&why)) << why;
  NodeOptions o = Good();
  o.zone_path = "";
  EXPECT_EQ(WhyNot(o).rfind("--zone: ", 0), 0u);
  o = Good();
  o.output = "csv:out.csv";
  EXPECT_EQ(WhyNot(o), "--output: expected jsonl:FILE (jsonl:- for standard output) or nothing, got 'csv:out.csv'");
  o.output = "jsonl:";
  EXPECT_EQ(WhyNot(o).rfind("--output: ", 0), 0u);
  o = Good();
  o.max_frames = -2;
  EXPECT_EQ(WhyNot(o), "--max-frames: expected -1 (all) or a count >= 0, got -2");
  o = Good();
  o.pipeline.detector.decimate = 0.5;
  EXPECT_EQ(WhyNot(o), "--decimate: expected 1..16, got 0.5");
  o = Good();
  o.pipeline.detector.threads = 0;
  EXPECT_EQ(WhyNot(o), "--threads: expected 1..64, got 0");
  o = Good();
  o.pipeline.detector.max_hamming = 3;
  EXPECT_EQ(WhyNot(o), "--max-hamming: expected 0..2 bits, got 3");
  o = Good();
  o.pipeline.detector.blur_sigma = -1;
  EXPECT_EQ(WhyNot(o).rfind("--blur: expected 0..10 px", 0), 0u);
  o = Good();
  o.pipeline.detector.min_decision_margin = -1;
  EXPECT_EQ(WhyNot(o).rfind("--min-margin: expected 0..255", 0), 0u);
  o = Good();
  o.pipeline.mapper.corner_sigma_px = -0.1;
  EXPECT_EQ(WhyNot(o).rfind("--corner-sigma: expected 0..10 px", 0), 0u);
  o = Good();
  o.source_options.file_fps = 0;
  EXPECT_EQ(WhyNot(o).rfind("--file-fps: expected 0.01..10000 Hz", 0), 0u);
  // The link's ranges hold with or without --aggregator.
  o = Good();
  o.queue_limit = 0;
  EXPECT_EQ(WhyNot(o), "--queue-limit: expected 1..100000 messages, got 0");
  o.aggregator = "tcp://127.0.0.1:5555";
  EXPECT_EQ(WhyNot(o), "--queue-limit: expected 1..100000 messages, got 0");
  o = Good();
  o.ping_period_s = 0;
  EXPECT_EQ(WhyNot(o), "--ping-period: expected 0.01..60 s, got 0");
  o = Good();
  o.clock_window = 0;
  EXPECT_EQ(WhyNot(o), "--clock-window: expected 1..4096 exchanges, got 0");
  // Run refuses them before touching any file.
  EXPECT_EQ(node::Run(o), 2);
}

TEST(NodeOptions, LinkOptionsDefaultToTheZoneNameAndIngestPortPlusTwo) {
  EXPECT_EQ(DefaultClockEndpoint("tcp://10.0.0.2:5555"), "tcp://10.0.0.2:5557");
  EXPECT_EQ(DefaultClockEndpoint("tcp://*:6000"), "tcp://*:6002");
  EXPECT_EQ(DefaultClockEndpoint("tcp://host"), "");  // no port
  EXPECT_EQ(DefaultClockEndpoint("tcp://host:http"), "");
  EXPECT_EQ(DefaultClockEndpoint("tcp://host:65534"), "");
  EXPECT_EQ(DefaultClockEndpoint("ipc:///tmp/birdseye"), "");
  NodeOptions o = Good();
  o.aggregator = "tcp://127.0.0.1:5555";
  o.queue_limit = 7;
  o.ping_period_s = 0.5;
  o.clock_window = 3;
  o.clock_best = 0.5;
  LinkOptions lo = MakeLinkOptions(o, "zone3");
  EXPECT_EQ(lo.endpoint, "tcp://127.0.0.1:5555");
  EXPECT_EQ(lo.clock_endpoint, "tcp://127.0.0.1:5557");
  EXPECT_EQ(lo.node_id, "zone3");
  EXPECT_EQ(lo.queue_limit, 7u);
  EXPECT_EQ(lo.ping_period_s, 0.5);
  EXPECT_EQ(lo.clock.window, 3);
  EXPECT_EQ(lo.clock.best_fraction, 0.5);
  o.node_id = "north";
  o.clock_endpoint = "tcp://127.0.0.1:7000";
  lo = MakeLinkOptions(o, "zone3");
  EXPECT_EQ(lo.node_id, "north");
  EXPECT_EQ(lo.clock_endpoint, "tcp://127.0.0.1:7000");
}

TEST(NodeOptions, ToStringNamesEveryFlag) {
  const std::string s = ToString(Good());
  for (const char* flag : {"zone=zone.yaml", "field=field.yaml", "source=images:frames", "output=jsonl:-", "max-frames=-1",
                           "aggregator=(none)", "clock-endpoint=", "node-id=", "publish=", "realtime=false", "queue-limit=64",
                           "ping-period=0.05s", "clock-window=1200", "clock-best=0.25", "mapping=ray", "decimate=1", "threads=1", "blur=0px", "max-hamming=1",
                           "min-margin=20", "refine=true", "corner-sigma=0.1px", "file-fps=30Hz"}) {
    EXPECT_NE(s.find(flag), std::string::npos) << flag << " in " << s;
  }
}

TEST(NodeOptions, ServeAloneIsCameraOnlyAndZoneAndFieldGoTogether) {
  NodeOptions o;
  o.source = "images:frames";
  EXPECT_NE(WhyNot(o).find("--zone: expected a zone file"), std::string::npos) << "neither, without --serve";
  o.serve.endpoint = "tcp://*:5560";
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  EXPECT_TRUE(CameraOnly(o));
  o.zone_path = "zone.yaml";
  EXPECT_FALSE(CameraOnly(o));
  EXPECT_EQ(WhyNot(o).rfind("--field: expected a field layout file with --zone", 0), 0u);
  o.zone_path = "";
  o.field_path = "field.yaml";
  EXPECT_EQ(WhyNot(o).rfind("--zone: expected a zone file", 0), 0u);
  o = Good();
  o.serve.endpoint = "tcp://*:5560";
  EXPECT_TRUE(o.Check(&why)) << why;
  EXPECT_FALSE(CameraOnly(o));
  o.serve.endpoint = "tcp://*";
  EXPECT_EQ(WhyNot(o).rfind("--serve: expected tcp://HOST:PORT", 0), 0u);
  o.serve.endpoint = "tcp://*:5560";
  o.serve.preview_fps = 5;
  EXPECT_EQ(WhyNot(o), "--preview-fps: expected a rate within (0, 2] Hz, got 5");
}

TEST(NodeRun, StartUpErrorsExitTwo) {
  NodeOptions o = Good();
  o.zone_path = "/nonexistent/zone.yaml";
  EXPECT_EQ(node::Run(o), 2);
}

}  // namespace
}  // namespace birdseye::node
