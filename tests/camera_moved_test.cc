// Camera moved, end to end on a simulated zone whose camera is knocked 3 mm and 0.2 degrees at
// t = 20 s: birdseye-node (sim: source, as fast as it renders, not --realtime) sends its
// statuses to a PULL socket standing in for the aggregator, whose core (aggregator::Aggregator)
// is fed them. camera_moved comes after the bump and never before; with --auto-reregister the
// node adopts the new pose and its robots are back within 1 mm of the simulator's truth. And an
// unbumped camera over 10 simulated minutes (every drift check fed to the aggregator's core, in
// process) never raises it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include "aggregator/aggregator.h"
#include "core/field/field_layout.h"
#include "core/pipeline/zone_pipeline.h"
#include "core/util/process.h"
#include "core/vision/zone.h"
#include "core/wire/wire.h"
#include "node/drift_monitor.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "tests/shell.h"

namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;
using namespace birdseye;
using messages::EventKind;

constexpr double kBumpS = 20;  // the knock, s from the start

// The zone: 960x540, 3 robots, noisy slightly blurred frames; the zone file holds the true
// mounting (the pose at t = 0), as a fresh calibration would.
sim::ZoneSceneOptions SceneOptions(double fps, bool bumped) {
  sim::ZoneSceneOptions so;
  so.width = 960;
  so.height = 540;
  so.fps = fps;
  so.render.supersample = 2;
  so.render.noise_sigma = 2.0;
  so.render.blur_sigma_px = 0.6;
  if (bumped) {
    sim::CameraBump b;
    b.t_s = kBumpS;
    b.dx = 0.003;
    b.dpitch_deg = 0.2;
    so.bumps.push_back(b);
  }
  return so;
}

void WriteZone(const fs::path& dir, const sim::ZoneSceneOptions& so) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const sim::ZoneScene scene = sim::MakeZoneScene(so);
  sim::SaveSceneOptions((dir / "scene.yaml").string(), so);
  field::SaveFieldLayout((dir / "field.yaml").string(), scene.layout);
  vision::Zone zone;
  zone.name = "zone1";
  zone.camera = scene.camera;
  zone.polygon_from_camera = scene.polygon_from_camera;
  vision::SaveZone((dir / "zone.yaml").string(), zone);
}

struct NodeRun {
  int status = -1;
  std::vector<messages::NodeStatus> statuses;  // in arrival order
  std::string log;
};

// Runs birdseye-node on dir's zone for `frames` frames with its statuses sent to a PULL socket
// bound here, and collects them until it exits.
NodeRun RunNode(const fs::path& dir, int frames, const std::vector<std::string>& extra) {
  zmq::context_t context;
  zmq::socket_t pull(context, zmq::socket_type::pull);
  pull.set(zmq::sockopt::linger, 0);
  pull.set(zmq::sockopt::rcvtimeo, 100);
  pull.bind("tcp://127.0.0.1:*");
  std::vector<std::string> args = {Bin("node", "birdseye-node"), "--zone", (dir / "zone.yaml").string(), "--field",
                                   (dir / "field.yaml").string(), "--source",
                                   "sim:" + (dir / "scene.yaml").string() + "?frames=" + std::to_string(frames), "--output",
                                   "jsonl:" + (dir / "out.jsonl").string(), "--aggregator", pull.get(zmq::sockopt::last_endpoint),
                                   "--log-level", "warn"};
  args.insert(args.end(), extra.begin(), extra.end());
  NodeRun run;
  const std::string log = (dir / "node.log").string();
  const pid_t pid = util::Spawn(args, log);
  std::optional<int> exited;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  int quiet_after_exit = 0;
  while (quiet_after_exit < 5) {
    zmq::message_t topic, payload;
    if (pull.recv(topic)) {
      if (!topic.more() || !pull.recv(payload)) continue;
      if (topic.to_string() != wire::kTopicStatus) continue;
      std::string why;
      const auto s = wire::DecodeNodeStatus(payload.to_string(), &why);
      EXPECT_TRUE(s) << why;
      if (s) run.statuses.push_back(*s);
      continue;
    }
    if (!exited) exited = util::WaitFor(pid, std::chrono::milliseconds(0));
    if (exited) ++quiet_after_exit;
    if (!exited && std::chrono::steady_clock::now() > deadline) {
      ADD_FAILURE() << "birdseye-node still running after 300 s: killed";
      exited = util::Terminate(pid, std::chrono::milliseconds(1000));
    }
  }
  run.status = *exited;
  std::ifstream in(log);
  run.log.assign(std::istreambuf_iterator<char>(in), {});
  return run;
}

// Feeds the statuses to the aggregator's core (one a second) and returns the camera events with
// the index of the status that caused each.
std::vector<std::pair<size_t, messages::Event>> CameraEvents(const std::vector<messages::NodeStatus>& statuses,
                                                             messages::ZoneHealth* last_health) {
  aggregator::Aggregator agg({}, {});
  std::vector<std::pair<size_t, messages::Event>> out;
  for (size_t i = 0; i < statuses.size(); ++i) {
    const int64_t t = static_cast<int64_t>(i + 1) * 1'000'000'000;
    std::vector<messages::Event> events = agg.FeedStatus(statuses[i], t);
    const auto w = agg.Tick(t + 1, &events);
    for (const auto& e : events) {
      if (e.kind == EventKind::kCameraMoved || e.kind == EventKind::kCameraSettled || e.kind == EventKind::kCameraReregistered) {
        out.emplace_back(i, e);
      }
    }
    if (!w.zones.empty()) *last_health = w.zones[0];
  }
  return out;
}

// Position errors (m) of the node's robots against the simulator's truth, per frame index.
std::map<int, std::vector<double>> RobotErrors(const fs::path& dir, const sim::ZoneScene& scene) {
  std::map<int, std::vector<double>> errors;
  std::ifstream lines(dir / "out.jsonl");
  std::string line;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    const double t = j["t_capture_ns"].get<int64_t>() * 1e-9;
    const auto truth = sim::RobotsAt(scene, t);
    for (const auto& d : j["detections"]) {
      for (const auto& r : truth) {
        if (r.name == d["robot"].get<std::string>()) {
          errors[j["frame"].get<int>()].push_back(std::hypot(d["x"].get<double>() - r.x, d["y"].get<double>() - r.y));
        }
      }
    }
  }
  return errors;
}

// RMS of the errors of frames [from, to), mm; and how many there were.
double RmsMm(const std::map<int, std::vector<double>>& errors, int from, int to, size_t* n) {
  double sum = 0;
  *n = 0;
  for (auto it = errors.lower_bound(from); it != errors.end() && it->first < to; ++it) {
    for (const double e : it->second) {
      sum += e * e;
      ++*n;
    }
  }
  return *n ? 1000 * std::sqrt(sum / *n) : 0.0;
}

constexpr double kFps = 5;
constexpr int kFrames = 70 * 5;  // 70 s: 20 s before the bump, 50 after

TEST(CameraMoved, ABumpedCameraRaisesItAfterTheBumpNeverBefore) {
  const fs::path dir = fs::path(testing::TempDir()) / "camera_moved_bump";
  const auto so = SceneOptions(kFps, true);
  WriteZone(dir, so);
  const NodeRun run = RunNode(dir, kFrames, {});
  ASSERT_EQ(run.status, 0) << run.log;
  ASSERT_GE(run.statuses.size(), 6u) << "too few statuses to judge";
  const sim::ZoneScene scene = sim::MakeZoneScene(so);
  const double truth_mm = node::FloorShiftRmsMm(scene.camera, sim::TruePoseAt(scene, 0), sim::TruePoseAt(scene, kBumpS));

  double largest_before = 0;
  for (const auto& s : run.statuses) {
    EXPECT_EQ(s.reregistrations, 0u);
    if (s.frames / kFps <= kBumpS && s.drift_tags > 0) largest_before = std::max(largest_before, s.drift_floor_mm);
  }
  messages::ZoneHealth health;
  const auto events = CameraEvents(run.statuses, &health);
  ASSERT_EQ(events.size(), 1u);
  const auto& [index, moved] = events[0];
  EXPECT_EQ(moved.kind, EventKind::kCameraMoved);
  EXPECT_EQ(moved.subject, "zone1");
  const double moved_at_s = run.statuses[index].frames / kFps;
  EXPECT_GT(moved_at_s, kBumpS);
  EXPECT_LT(moved_at_s, kBumpS + 15);  // the 10 s window half full of the new mounting, and 2 statuses
  EXPECT_GT(moved.value, 3.0);
  // The final figures (the window holds the new mounting only) against the two true poses.
  const messages::NodeStatus& last = run.statuses.back();
  EXPECT_EQ(last.frames, static_cast<uint64_t>(kFrames));
  EXPECT_EQ(last.drift_tags, 12u);
  EXPECT_NEAR(last.drift_floor_mm, truth_mm, 0.2 * truth_mm);
  EXPECT_TRUE(health.degraded);
  EXPECT_EQ(health.drift_floor_mm, last.drift_floor_mm);
  std::printf("bump: true floor shift %.3f mm; camera_moved at t = %.1f s (value %.3f mm); final drift_floor %.3f mm, drift %.3f mm, "
              "%.3f px; largest drift_floor before the bump %.3f mm; %zu statuses\n",
              truth_mm, moved_at_s, moved.value, last.drift_floor_mm, last.drift_mm, last.drift_px, largest_before, run.statuses.size());
  EXPECT_LT(largest_before, 0.75);

  // What the bump does to the output: the robots are off by about the floor shift.
  const auto errors = RobotErrors(dir, scene);
  size_t n_before, n_after;
  const double before = RmsMm(errors, 0, static_cast<int>(kBumpS * kFps), &n_before);
  const double after = RmsMm(errors, static_cast<int>(kBumpS * kFps), kFrames, &n_after);
  std::printf("bump: robot error RMS %.3f mm before (%zu), %.3f mm after (%zu)\n", before, n_before, after, n_after);
  ASSERT_GT(n_before, 50u);
  ASSERT_GT(n_after, 50u);
  EXPECT_LT(before, 1.0);
  EXPECT_GT(after, 3.0);
}

TEST(CameraMoved, AutoReregisterAdoptsTheNewPoseAndTheRobotsComeBack) {
  const fs::path dir = fs::path(testing::TempDir()) / "camera_moved_reregister";
  const auto so = SceneOptions(kFps, true);
  WriteZone(dir, so);
  const NodeRun run = RunNode(dir, kFrames, {"--auto-reregister"});
  ASSERT_EQ(run.status, 0) << run.log;
  EXPECT_NE(run.log.find("adopted the live pose"), std::string::npos) << run.log;
  const std::string file_id = vision::LoadZone((dir / "zone.yaml").string()).calibration_id;

  // The first status after the adoption: the frames it counts used the old pose.
  size_t first = run.statuses.size();
  for (size_t i = 0; i < run.statuses.size(); ++i) {
    const auto& s = run.statuses[i];
    if (s.reregistrations > 0 && first == run.statuses.size()) first = i;
    EXPECT_EQ(s.calibration_id != file_id, s.reregistrations > 0) << "status " << i;
  }
  ASSERT_LT(first, run.statuses.size()) << "never re-registered";
  EXPECT_EQ(run.statuses.back().reregistrations, 1u);
  const int adopted_frame = static_cast<int>(run.statuses[first].frames);
  EXPECT_GT(adopted_frame / kFps, kBumpS + 9);  // only once the window holds the new mounting alone
  EXPECT_LT(run.statuses.back().drift_floor_mm, 0.75);

  messages::ZoneHealth health;
  const auto events = CameraEvents(run.statuses, &health);
  std::vector<EventKind> kinds;
  for (const auto& [i, e] : events) kinds.push_back(e.kind);
  // Moved before the window had settled, then re-registered (which settles it); or, when the
  // statuses came too far apart for 2 in a row past the threshold, re-registered only.
  if (kinds.size() == 3) {
    EXPECT_EQ(kinds, (std::vector<EventKind>{EventKind::kCameraMoved, EventKind::kCameraReregistered, EventKind::kCameraSettled}));
  } else {
    EXPECT_EQ(kinds, std::vector<EventKind>{EventKind::kCameraReregistered});
  }
  EXPECT_FALSE(health.degraded);

  const sim::ZoneScene scene = sim::MakeZoneScene(so);
  const auto errors = RobotErrors(dir, scene);
  size_t n_before, n_moved, n_after;
  const double before = RmsMm(errors, 0, static_cast<int>(kBumpS * kFps), &n_before);
  const double moved = RmsMm(errors, static_cast<int>(kBumpS * kFps), adopted_frame, &n_moved);
  const double after = RmsMm(errors, adopted_frame, kFrames, &n_after);
  std::printf("re-register: adopted by frame %d (t = %.1f s); robot error RMS %.3f mm before the bump (%zu), %.3f mm until adopted "
              "(%zu), %.3f mm after (%zu)\n",
              adopted_frame, adopted_frame / kFps, before, n_before, moved, n_moved, after, n_after);
  ASSERT_GT(n_after, 50u);
  EXPECT_GT(moved, 3.0);
  EXPECT_LT(after, 1.0);
}

TEST(CameraMoved, AnUnbumpedCameraNeverRaisesItInTenSimulatedMinutes) {
  // In process, so that every drift check (not only the ones a status happens to carry) reaches
  // the aggregator's core: the node's pipeline and drift monitor on the sim: source's frames.
  const auto so = SceneOptions(2, false);
  const sim::ZoneScene scene = sim::MakeZoneScene(so);
  vision::Zone zone;
  zone.name = "zone1";
  zone.camera = scene.camera;
  zone.polygon_from_camera = scene.polygon_from_camera;
  zone.calibration_id = vision::CalibrationId(zone);
  pipeline::ZonePipelineOptions po;
  pipeline::ZonePipeline pipe(zone, scene.layout, po);
  node::DriftMonitor drift(zone, scene.layout, node::WithRefiner(node::DriftOptions{}, po.refiner));
  const sim::ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, so.render);
  aggregator::Aggregator agg({}, {});
  double largest = 0, sum = 0, pipeline_s = 0, drift_s = 0;
  int checks = 0, measured = 0, raised = 0;
  const int frames = static_cast<int>(600 * so.fps);
  for (int k = 0; k < frames; ++k) {
    pipeline::Frame f;
    f.seq = k;
    f.t_capture_ns = static_cast<int64_t>(k * 1e9 / so.fps);
    f.gray = renderer.Render(sim::RobotsAt(scene, k / so.fps), k);
    const auto t0 = std::chrono::steady_clock::now();
    const auto result = pipe.Feed(f);
    const auto t1 = std::chrono::steady_clock::now();
    const bool checked = drift.Feed(f.gray, result.known_detections, f.t_capture_ns);
    pipeline_s += std::chrono::duration<double>(t1 - t0).count();
    drift_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    if (!checked) continue;
    ++checks;
    messages::NodeStatus st;
    st.node_id = "zone1";
    node::FillDrift(drift.report(), 0, &st);
    if (st.drift_tags > 0) {
      ++measured;
      largest = std::max(largest, st.drift_floor_mm);
      sum += st.drift_floor_mm;
    }
    std::vector<messages::Event> events = agg.FeedStatus(st, f.t_capture_ns);
    agg.Tick(f.t_capture_ns + 1, &events);
    for (const auto& e : events) raised += e.kind == EventKind::kCameraMoved;
  }
  std::printf("unbumped, 600 s at %.0f fps: %d checks, %d measured; drift_floor mean %.3f mm, largest %.3f mm (threshold 3 mm: margin x%.0f)\n",
              so.fps, checks, measured, measured ? sum / measured : 0.0, largest, largest > 0 ? 3 / largest : 0.0);
  std::printf("cost: pipeline %.2f ms a frame, drift check %.2f ms a check (%.0f %% of a frame's pipeline)\n", 1e3 * pipeline_s / frames,
              1e3 * drift_s / checks, 100 * drift_s / pipeline_s);
  testing::Test::RecordProperty("largest_drift_floor_mm", std::to_string(largest));
  EXPECT_EQ(checks, frames);  // 2 fps: every frame is a check
  EXPECT_GT(measured, frames - 5);
  EXPECT_EQ(raised, 0);
  EXPECT_LT(largest, 0.75);
}

}  // namespace
