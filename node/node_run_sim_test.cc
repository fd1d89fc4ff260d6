// The node's run loop in-process: a simulated zone (the sim: source plugin) through Run() to a
// JSON-lines file and to a PULL socket standing in for the aggregator. Built with the tools,
// which build the plugin and the scene helpers it writes its files with.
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
  o.pipeline.timing.readout_time_s = 0.030;  // --readout-time 0.03 --exposure-time 0.004
  o.pipeline.timing.exposure_time_s = 0.004;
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
    const int64_t t_frame = j["t_capture_ns"].get<int64_t>();
    EXPECT_EQ(t_frame, static_cast<int64_t>(n * 1e9 / so.fps));
    // Each detection at its own instant: its centre row's share of the 30 ms readout + 2 ms.
    for (const auto& d : j["detections"]) {
      std::array<Eigen::Vector2d, 4> c;
      for (int k = 0; k < 4; ++k) c[k] = Eigen::Vector2d(d["corners_px"][k][0].get<double>(), d["corners_px"][k][1].get<double>());
      const double row = pipeline::TagCentreRow(c);
      EXPECT_NEAR(d["t"].get<double>(), t_frame * 1e-9 + row / 359 * 0.030 + 0.002, 1e-9);
      EXPECT_GT(d["t"].get<double>(), t_frame * 1e-9 + 0.002 + 0.001);  // no robot in the top 12 rows
    }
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
      EXPECT_EQ(s->config_source, "files");
      EXPECT_EQ(s->site_revision, "");
      EXPECT_GT(s->uptime_s, 0);
      EXPECT_LT(s->uptime_s, 60);
      EXPECT_EQ(s->bad_frames, 0u);
      EXPECT_EQ(s->serve_endpoint, "");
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
    for (const auto& d : f->detections) {
      const double row = pipeline::TagCentreRow(d.corners_px);
      EXPECT_NEAR(d.t_capture_ns, f->t_capture_ns + (row / 359 * 0.030 + 0.002) * 1e9, 1.5);
    }
  }
  EXPECT_EQ(seqs, (std::set<uint64_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(frame_detections, detections);
  EXPECT_GE(statuses, 1);
}

}  // namespace
}  // namespace birdseye::node
