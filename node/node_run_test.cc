// The node's run loop in-process: a simulated zone through Run() to a JSON-lines file and to a
// PULL socket standing in for the aggregator; and the options' checks.
#include "node/node_run.h"

#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include "core/field/field_layout.h"
#include "core/vision/zone.h"
#include "core/wire/wire.h"
#include "sim/scene.h"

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
  EXPECT_EQ(WhyNot(o), "--clock-window: expected 1..1024 exchanges, got 0");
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
  LinkOptions lo = MakeLinkOptions(o, "zone3");
  EXPECT_EQ(lo.endpoint, "tcp://127.0.0.1:5555");
  EXPECT_EQ(lo.clock_endpoint, "tcp://127.0.0.1:5557");
  EXPECT_EQ(lo.node_id, "zone3");
  EXPECT_EQ(lo.queue_limit, 7u);
  EXPECT_EQ(lo.ping_period_s, 0.5);
  EXPECT_EQ(lo.clock.window, 3);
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
                           "ping-period=1s", "clock-window=8", "mapping=ray", "decimate=1", "threads=1", "blur=0px", "max-hamming=1",
                           "min-margin=20", "refine=true", "corner-sigma=0.1px", "file-fps=30Hz"}) {
    EXPECT_NE(s.find(flag), std::string::npos) << flag << " in " << s;
  }
}

TEST(NodeRun, ASimulatedZoneToJsonLinesAndToTheAggregator) {
  const fs::path dir = fs::path(testing::TempDir()) / "node_run";
  fs::remove_all(dir);
  fs::create_directories(dir);
  sim::ZoneSceneOptions so;
  so.width = 640;
  so.height = 360;
  so.robots = 2;
  so.render.supersample = 1;
  const sim::ZoneScene scene = sim::MakeZoneScene(so);
  sim::SaveSceneOptions((dir / "scene.yaml").string(), so);
  vision::Zone zone;
  zone.name = "zone5";
  zone.camera = scene.camera;
  zone.polygon_from_camera = scene.polygon_from_camera;
  vision::SaveZone((dir / "zone.yaml").string(), zone);
  field::SaveFieldLayout((dir / "field.yaml").string(), scene.layout);

  zmq::context_t context;
  zmq::socket_t pull(context, zmq::socket_type::pull);
  pull.set(zmq::sockopt::linger, 0);
  pull.set(zmq::sockopt::rcvtimeo, 2000);
  pull.bind("tcp://127.0.0.1:*");

  NodeOptions o;
  o.zone_path = (dir / "zone.yaml").string();
  o.field_path = (dir / "field.yaml").string();
  o.source = "sim:" + (dir / "scene.yaml").string() + "?frames=6";
  o.output = "jsonl:" + (dir / "out.jsonl").string();
  o.aggregator = pull.get(zmq::sockopt::last_endpoint);
  o.clock_endpoint = "";  // the ingest port + 2: nothing there, the clock stays unknown
  NodeSummary summary;
  ASSERT_EQ(node::Run(o, &summary), 0);
  EXPECT_EQ(summary.frames, 6u);
  EXPECT_EQ(summary.bad_frames, 0u);
  EXPECT_EQ(summary.link_dropped, 0u);

  // The file: one line per frame, in order, at the scene's frame times.
  std::ifstream lines(dir / "out.jsonl");
  std::string line;
  int n = 0;
  uint64_t detections = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["frame"].get<int>(), n);
    EXPECT_EQ(j["t_capture_ns"].get<int64_t>(), static_cast<int64_t>(n * 1e9 / so.fps));
    detections += j["detections"].size();
    ++n;
  }
  EXPECT_EQ(n, 6);
  EXPECT_EQ(detections, summary.detections);
  EXPECT_GT(detections, 0u);

  // The aggregator: the same 6 frames under the zone's name, and statuses.
  const std::string calibration_id = vision::LoadZone(o.zone_path).calibration_id;
  ASSERT_FALSE(calibration_id.empty());
  std::string why;
  std::set<uint64_t> seqs;
  int statuses = 0;
  uint64_t frame_detections = 0;
  for (int k = 0; k < 20 && seqs.size() < 6; ++k) {
    zmq::message_t topic, payload;
    if (!pull.recv(topic)) break;
    ASSERT_TRUE(topic.more());
    ASSERT_TRUE(pull.recv(payload));
    if (topic.to_string() == wire::kTopicStatus) {
      const auto s = wire::DecodeNodeStatus(payload.to_string(), &why);
      ASSERT_TRUE(s) << why;
      EXPECT_EQ(s->node_id, "zone5");
      EXPECT_EQ(s->calibration_id, calibration_id);
      ++statuses;
      continue;
    }
    ASSERT_EQ(topic.to_string(), wire::kTopicFrame);
    const auto f = wire::DecodeZoneFrame(payload.to_string(), &why);
    ASSERT_TRUE(f) << why;
    EXPECT_EQ(f->node_id, "zone5");
    EXPECT_EQ(f->image_width, 640u);
    seqs.insert(f->seq);
    frame_detections += f->detections.size();
  }
  EXPECT_EQ(seqs, (std::set<uint64_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(frame_detections, detections);
  EXPECT_GE(statuses, 1);
}

TEST(NodeRun, StartUpErrorsExitTwo) {
  NodeOptions o = Good();
  o.zone_path = "/nonexistent/zone.yaml";
  EXPECT_EQ(node::Run(o), 2);
}

}  // namespace
}  // namespace birdseye::node
