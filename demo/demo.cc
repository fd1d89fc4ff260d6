#include "demo/demo.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <zmq.hpp>

#include "aggregator/belief_client.h"
#include "calib/zone_calib.h"
#include "core/geometry/camera_io.h"
#include "core/util/clock.h"
#include "core/util/journal.h"
#include "core/util/logging.h"
#include "core/util/process.h"
#include "core/vision/zone.h"
#include "core/record/log_reader.h"
#include "core/wire/wire.h"
#include "demo/scoring.h"
#include "net/security.h"
#include "sim/world.h"
#include "core/util/config_error.h"

namespace birdseye::demo {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

std::string FindProgram(const std::string& bin_dir, const std::string& sub, const std::string& name) {
  std::vector<fs::path> candidates;
  if (!bin_dir.empty()) candidates.push_back(fs::path(bin_dir) / name);
  const fs::path self = fs::read_symlink("/proc/self/exe").parent_path();
  candidates.push_back(self.parent_path() / sub / name);  // build tree: build/demo/.. /node/
  candidates.push_back(self / name);                      // installed side by side
  for (const auto& c : candidates) {
    if (fs::exists(c)) return c.string();
  }
  return "";
}

bool PortFree(int port) {
  try {
    zmq::context_t ctx;
    zmq::socket_t s(ctx, zmq::socket_type::pull);
    s.set(zmq::sockopt::linger, 0);
    s.bind("tcp://127.0.0.1:" + std::to_string(port));
    return true;
  } catch (const zmq::error_t&) {
    return false;
  }
}

// The processes the demo started; whichever are still running when it leaves early (an
// exception) are stopped.
class Children {
 public:
  ~Children() {
    for (pid_t p : pids_) {
      try {
        util::Terminate(p, milliseconds(2000));
      } catch (const std::exception&) {
        // Already reaped elsewhere: nothing left to stop.
      }
    }
  }
  pid_t Add(pid_t pid) {
    pids_.push_back(pid);
    return pid;
  }
  // Ends pid: waits up to `wait` for it to end by itself, then stops it with `grace`.
  // A child that cannot be waited for (already reaped) is forgotten with a warning: stopping
  // the others and scoring the run matter more.
  void Stop(pid_t pid, milliseconds wait, milliseconds grace) {
    try {
      if (!util::WaitFor(pid, wait)) util::Terminate(pid, grace);
    } catch (const std::exception& e) {
      BE_LOG_WARN("demo: process {}: {}", pid, e.what());
    }
    pids_.erase(std::remove(pids_.begin(), pids_.end(), pid), pids_.end());
  }

 private:
  std::vector<pid_t> pids_;
};

// r1 is a student's robot that localises itself 3 cm off in x and -2 cm in y with 5 mm noise,
// and reports the robots it sees within 2 m (2 cm noise, each missed one time in ten) and now
// and then a ball that is not there: its beliefs go to the aggregator like a real robot's.
class StudentRobot {
 public:
  static constexpr double kDx = 0.03, kDy = -0.02;  // its localisation's offset, m
  static constexpr double kViewRadius = 2.0;        // it reports robots within this, m

  StudentRobot(const sim::World& world, int64_t start_ns, double seconds, const std::string& ingest)
      : world_(world), start_ns_(start_ns), end_ns_(start_ns + static_cast<int64_t>(seconds * 1e9)), sender_(ingest),
        next_ns_(start_ns) {}

  // Sends a belief at 20 Hz while the robots drive; now_ns: wall clock.
  void Tick(int64_t now_ns) {
    if (now_ns < next_ns_ || now_ns >= end_ns_) return;
    next_ns_ = now_ns + 50'000'000;
    const auto truth = sim::WorldRobotsAt(world_, (now_ns - start_ns_) * 1e-9);
    messages::Belief b;
    b.robot = truth.at(0).name;
    b.t_ns = now_ns;
    b.has_pose = true;
    b.x = truth[0].x + kDx + 0.005 * noise_(rng_);
    b.y = truth[0].y + kDy + 0.005 * noise_(rng_);
    b.yaw = truth[0].yaw + 0.01 * noise_(rng_);
    for (size_t k = 1; k < truth.size(); ++k) {
      if (std::hypot(truth[k].x - truth[0].x, truth[k].y - truth[0].y) > kViewRadius || unit_(rng_) < 0.1) continue;
      b.objects.push_back({truth[k].name, truth[k].x + 0.02 * noise_(rng_), truth[k].y + 0.02 * noise_(rng_)});
    }
    if (unit_(rng_) < 0.05) {
      b.objects.push_back({"ball", truth[0].x + 1.0, truth[0].y + 1.0});  // nothing there
      ++phantoms_;
    }
    sender_.Send(b);
  }
  int phantoms() const { return phantoms_; }

 private:
  const sim::World& world_;
  int64_t start_ns_, end_ns_;
  aggregator::BeliefSender sender_;
  int64_t next_ns_;
  std::mt19937 rng_{7};
  std::normal_distribution<double> noise_{0.0, 1.0};
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  int phantoms_ = 0;
};

// The world: a grid of cameras as close to square as the zone count allows.
sim::WorldOptions WorldFor(const DemoOptions& o) {
  sim::WorldOptions wo;
  wo.zones_x = o.zones;
  wo.zones_y = 1;
  for (int y = static_cast<int>(std::sqrt(o.zones)); y >= 1; --y) {
    if (o.zones % y == 0) {
      wo.zones_y = y;
      wo.zones_x = o.zones / y;
      break;
    }
  }
  wo.robots = o.robots;
  wo.fps = o.fps;
  wo.width = o.width;
  wo.height = o.height;
  wo.render.supersample = 2;
  wo.render.noise_sigma = 1.5;
  wo.render.blur_sigma_px = 0.6;
  if (o.camera == "pi") {
    wo.render.noise_sigma = 0;  // the gain noise instead
    ApplyPiCamera(&wo.readout_time_s, &wo.render);
  }
  return wo;
}

// Registers every zone from a floor view, as birdseye-calib zone does, and writes its files;
// false (with the error printed) when one fails.
bool RegisterZones(const sim::World& world, const fs::path& out) {
  for (size_t i = 0; i < world.cameras.size(); ++i) {
    const auto& cam = world.cameras[i];
    const fs::path dir = out / cam.name;
    fs::create_directories(dir);
    const sim::ZoneScene scene = sim::CameraScene(world, i);
    const sim::ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, scene.options.render);
    const cv::Mat floor = renderer.Render({}, 999);
    cv::imwrite((dir / "floor.png").string(), floor);
    geometry::SaveCamera((dir / "camera.yaml").string(), cam.camera, geometry::CameraFileFormat::kOpenCv);
    calib::ZoneCalibOptions zo;
    zo.name = cam.name;
    std::string why;
    const auto z = calib::CalibrateZone(cam.camera, world.layout, floor, zo, &why);
    if (!z) {
      util::PrintError("birdseye-demo", cam.name + ": zone registration failed: " + why);
      return false;
    }
    vision::SaveZone((dir / "zone.yaml").string(), z->zone);
    std::printf("  %s: %zu floor tags, registration RMS %.3f px\n", cam.name.c_str(), z->zone.tags_used.size(), z->zone.residual_px);
  }
  return true;
}

// The nodes' detections as recorded, scored at their own instants and at the frame's time.
void ScoreRecordedFrames(const fs::path& log_dir, RunScorer* scorer) {
  std::string why;
  for (const auto& m : record::ReadTopics(record::Segments(log_dir.string()), {wire::kTopicFrame})) {
    if (const auto f = wire::DecodeZoneFrame(m.data, &why)) scorer->OnZoneFrame(*f);
  }
}

void PrintScore(const RunScore& score) {
  std::printf("%-6s %8s %10s %10s %10s %12s\n", "robot", "samples", "mean_mm", "p95_mm", "max_mm", "mean_yaw_deg");
  for (const auto& r : score.robots) {
    std::printf("%-6s %8zu %10.3f %10.3f %10.3f %12.3f\n", r.robot.c_str(), r.samples, r.mean_mm, r.p95_mm, r.max_mm,
                r.mean_yaw_deg);
  }
  std::printf("%-6s %18s %18s %14s\n", "robot", "finish crossings", "expected (truth)", "corner visits");
  for (const auto& r : score.robots) {
    std::printf("%-6s %18llu %18d %14llu\n", r.robot.c_str(), static_cast<unsigned long long>(r.finish_crossings),
                r.finish_crossings_truth, static_cast<unsigned long long>(r.corner_visits));
  }
}

// Each zone's frames from its camera to the aggregator; `frames` is what each camera gives.
void PrintZoneFrames(const RunScore& score, int frames) {
  std::printf("frames per zone (each camera gives %d; dropped: given while its node was still busy with the last one):\n", frames);
  std::printf("%-6s %9s %10s %8s %11s %13s %9s\n", "zone", "captured", "processed", "dropped", "unreadable", "link dropped",
              "received");
  for (const auto& [zone, z] : score.zones) {
    std::printf("%-6s %9llu %10llu %8llu %11llu %13llu %9llu%s\n", zone.c_str(), static_cast<unsigned long long>(z.captured),
                static_cast<unsigned long long>(z.processed), static_cast<unsigned long long>(z.dropped),
                static_cast<unsigned long long>(z.unreadable), static_cast<unsigned long long>(z.link_dropped),
                static_cast<unsigned long long>(z.received), z.final ? "" : "  (no final status from the node: counts so far)");
  }
}

}  // namespace

void ApplyPiCamera(double* readout_time_s, sim::RenderOptions* render) {
  *readout_time_s = 0.025;
  render->exposure_s = 0.004;
  // 8 instants a row (steps of ~0.2 px at 1 m/s here) rather than the automatic 0.1 px steps:
  // the nodes render live, and the automatic count costs ~27x the ideal frame.
  render->exposure_samples = 8;
  render->jpeg_quality = 90;
  render->gain = 2;
  render->read_noise = 0.7;
  render->full_well = 4500;
  render->vignetting = 0.3;
}

bool DemoOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (out.empty()) return fail("--out must name a folder");
  if (!(seconds > 0 && seconds <= 3600)) return fail("--seconds must be within (0, 3600]");
  if (zones < 1 || zones > 16) return fail("--zones must be 1..16");
  if (robots < 1 || robots > 10) return fail("--robots must be 1..10");
  if (!(fps > 0 && fps <= 60)) return fail("--fps must be within (0, 60]");
  if (width < 160 || width > 4096) return fail("--width must be 160..4096 px");
  if (height < 120 || height > 4096) return fail("--height must be 120..4096 px");
  if (base_port != 0 && (base_port < 1024 || base_port > 65533)) return fail("--base-port must be 0 (pick) or 1024..65533");
  if (viewer != "auto" && viewer != "on" && viewer != "off") return fail("--viewer must be auto, on or off, not '" + viewer + "'");
  if (camera != "ideal" && camera != "pi") return fail("--camera must be ideal or pi, not '" + camera + "'");
  return true;
}

std::string ToString(const DemoOptions& o) {
  std::ostringstream s;
  s << "out=" << o.out << " seconds=" << o.seconds << " zones=" << o.zones << " robots=" << o.robots << " fps=" << o.fps
    << " width=" << o.width << " height=" << o.height << " base-port=" << o.base_port
    << " bin-dir=" << (o.bin_dir.empty() ? "(beside this program)" : o.bin_dir) << " viewer=" << o.viewer << " camera=" << o.camera;
  return s.str();
}

int RunDemo(const DemoOptions& o) {
  std::string why;
  if (!o.Check(&why)) {
    util::PrintError("birdseye-demo", why);
    return 2;
  }
  BE_LOG_INFO("birdseye-demo: {}", ToString(o));
  const std::string node_bin = FindProgram(o.bin_dir, "node", "birdseye-node");
  const std::string agg_bin = FindProgram(o.bin_dir, "aggregator", "birdseye-aggregator");
  if (node_bin.empty() || agg_bin.empty()) {
    util::PrintError("birdseye-demo", "cannot find birdseye-node and birdseye-aggregator (give --bin-dir)");
    return 2;
  }
  const fs::path out(o.out);
  fs::remove_all(out / "log");
  fs::create_directories(out);

  const sim::WorldOptions wo = WorldFor(o);
  const sim::World world = sim::MakeWorld(wo);
  sim::SaveWorldOptions((out / "world.yaml").string(), wo);
  field::SaveFieldLayout((out / "field.yaml").string(), world.layout);
  std::printf("world: %.1f x %.1f m, %d zones (%d x %d), %d robots, %dx%d at %.0f fps\n", world.layout.width,
              world.layout.length, o.zones, wo.zones_x, wo.zones_y, o.robots, o.width, o.height, o.fps);
  if (o.camera == "pi") {
    std::printf("camera: pi (rolling shutter %.0f ms readout, %.0f ms exposure, JPEG %d, gain %g)\n", 1000 * wo.readout_time_s,
                1000 * wo.render.exposure_s, wo.render.jpeg_quality, wo.render.gain);
  }
  if (!RegisterZones(world, out)) return 1;

  int port = o.base_port;
  if (port == 0) {
    for (port = 17555; port < 40000; port += 3) {
      if (PortFree(port) && PortFree(port + 1) && PortFree(port + 2)) break;
    }
  }
  const std::string host = "tcp://127.0.0.1:";
  const std::string ingest = host + std::to_string(port), pub = host + std::to_string(port + 1),
                    clock = host + std::to_string(port + 2);
  const double lead_s = 3.0 + 0.5 * o.zones;  // time for every process to start before the robots move
  Children children;
  const pid_t agg = children.Add(
      util::Spawn({agg_bin, "--field", (out / "field.yaml").string(), "--listen", ingest, "--publish", pub, "--clock", clock,
                   "--record", (out / "log").string(), "--seconds", std::to_string(o.seconds + lead_s + 3), "--log-level", "warn"},
                  (out / "aggregator.log").string()));
  const int64_t start_ns = util::WallNs() + static_cast<int64_t>(lead_s * 1e9);
  const int frames = static_cast<int>(o.seconds * o.fps);
  std::vector<pid_t> nodes;
  for (const auto& cam : world.cameras) {
    const std::string source = "sim:" + (out / "world.yaml").string() + "?zone=" + cam.name + "&live=1&start=" +
                               std::to_string(start_ns) + "&frames=" + std::to_string(frames);
    nodes.push_back(children.Add(util::Spawn({node_bin, "--zone", (out / cam.name / "zone.yaml").string(), "--field",
                                              (out / "field.yaml").string(), "--source", source, "--aggregator", ingest,
                                              "--node-id", cam.name, "--output", "", "--decimate", "2", "--log-level", "warn"},
                                             (out / cam.name / "node.log").string())));
  }

  pid_t viewer = -1;
  const bool want_viewer = o.viewer == "on" || (o.viewer == "auto" && std::getenv("DISPLAY") && *std::getenv("DISPLAY"));
  const std::string viewer_bin = FindProgram(o.bin_dir, "viewer", "birdseye-viewer");
  if (want_viewer && !viewer_bin.empty()) {
    std::vector<std::string> args = {viewer_bin, "--field", (out / "field.yaml").string(), "--subscribe", pub};
    for (const auto& cam : world.cameras) {
      args.push_back("--zone");
      args.push_back((out / cam.name / "zone.yaml").string());
    }
    try {
      viewer = children.Add(util::Spawn(args, (out / "viewer.log").string()));
    } catch (const std::runtime_error& e) {
      BE_LOG_WARN("birdseye-demo: {}", e.what());  // the run goes on without it
    }
    std::printf("viewer: %s (close it any time; replay later with birdseye-viewer --field %s --replay %s)\n",
                viewer > 0 ? "opened" : "could not start", (out / "field.yaml").c_str(), (out / "log").c_str());
  }
  // Watch the world like a viewer or a robot would.
  zmq::context_t ctx;
  zmq::socket_t sub(ctx, zmq::socket_type::sub);
  sub.set(zmq::sockopt::linger, 0);
  sub.set(zmq::sockopt::subscribe, "");
  net::Secure(&sub, net::SocketKind::kWorld);
  sub.connect(pub);
  RunScorer scorer([&world](double tau_s) { return sim::WorldRobotsAt(world, tau_s); }, start_ns, o.seconds, o.robots);
  StudentRobot student(world, start_ns, o.seconds, ingest);
  const int64_t end_ns = start_ns + static_cast<int64_t>((o.seconds + 1.0) * 1e9);
  int64_t next_print = start_ns;
  const bool tty = isatty(1);
  // One message from the aggregator into the scorer; after the run only the frame counts. The
  // topic of the message, "" when none was waiting.
  auto receive = [&](bool in_run) -> std::string {
    zmq::message_t topic, body;
    if (!sub.recv(topic, zmq::recv_flags::dontwait)) return "";
    if (!topic.more() || !sub.recv(body, zmq::recv_flags::dontwait)) return "";
    const std::string t = topic.to_string();
    if (t == wire::kTopicTrack && in_run) {
      // Tracks just updated by a zone frame: scored against the truth at their time.
      if (const auto w = wire::DecodeWorldState(body.to_string(), &why)) scorer.OnTracks(*w);
    } else if (t == wire::kTopicWorld) {
      if (const auto w = wire::DecodeWorldState(body.to_string(), &why)) {
        if (in_run) {
          scorer.OnWorld(*w);
        } else {
          scorer.OnZoneCounts(*w);
        }
      }
    } else if (t == wire::kTopicEvent && in_run) {
      if (const auto e = wire::DecodeEvent(body.to_string(), &why)) scorer.OnEvent(*e);
    } else if (t == wire::kTopicStatus) {
      if (const auto st = wire::DecodeNodeStatus(body.to_string(), &why)) scorer.OnStatus(*st);
    }
    return t;
  };
  while (util::WallNs() < end_ns) {
    student.Tick(util::WallNs());
    if (receive(true).empty()) std::this_thread::sleep_for(milliseconds(2));
    const int64_t now = util::WallNs();
    if (now >= next_print) {
      next_print = now + (tty ? 1'000'000'000 : 5'000'000'000);  // a log file gets a line every 5 s
      int confirmed = 0, fresh = 0;
      for (const auto& tr : scorer.last_world().tracks) confirmed += tr.state == messages::TrackState::kConfirmed;
      for (const auto& z : scorer.last_world().zones) fresh += !z.stale;
      std::printf("%s  t=%5.1f s  tracks %d/%d confirmed  zones %d/%d fresh  mean error %.2f mm  hand-overs %llu   %s", tty ? "\r" : "",
                  std::max(0.0, (now - start_ns) * 1e-9), confirmed, o.robots, fresh, o.zones, scorer.MeanErrorMm(),
                  static_cast<unsigned long long>(scorer.handovers()), tty ? "" : "\n");
      std::fflush(stdout);
    }
  }
  std::printf("\n");
  // The frame counts are final once every node has sent its last status (after its camera
  // ended) and a world state after that carries the aggregator's count: listen up to 5 s more.
  const int64_t counts_until = util::WallNs() + 5'000'000'000;
  int worlds_after_final = 0;
  while (util::WallNs() < counts_until && worlds_after_final < 2) {
    const std::string t = receive(false);
    if (t.empty()) std::this_thread::sleep_for(milliseconds(2));
    worlds_after_final += t == wire::kTopicWorld && scorer.AllZonesFinal(o.zones);
  }
  // The nodes end after their last frame; the viewer and the aggregator are stopped.
  for (pid_t p : nodes) children.Stop(p, milliseconds(5000), milliseconds(5000));
  if (viewer > 0) children.Stop(viewer, milliseconds(0), milliseconds(5000));
  children.Stop(agg, milliseconds(0), milliseconds(10000));

  std::vector<std::string> robots;
  for (const auto& r : world.layout.robots) robots.push_back(r.name);
  try {
    ScoreRecordedFrames(out / "log", &scorer);
  } catch (const std::exception& e) {
    BE_LOG_WARN("birdseye-demo: could not read the recorded zone frames: {}", e.what());
  }
  const RunScore score = scorer.Score(robots, world.layout.lines.at(0));
  PrintScore(score);
  const DetectionTiming& dt = score.detections;
  std::printf("node detections: %zu (%zu with their own instant): with per-detection timing: %.3f mm, frame time: %.3f mm "
              "(mean; p95 %.3f / %.3f mm)\n", dt.samples, dt.own_instants, dt.own_mean_mm, dt.frame_mean_mm, dt.own_p95_mm,
              dt.frame_p95_mm);
  std::vector<std::string> logs;
  for (const auto& f : fs::directory_iterator(out / "log")) logs.push_back(f.path().string());
  std::sort(logs.begin(), logs.end());
  nlohmann::json summary = SummaryJson(score, logs);
  // Evaluate r1's beliefs against the recorded ground truth, as a class would afterwards.
  try {
    const std::string r1 = world.layout.robots.at(0).name;
    if (const auto b = ScoreBeliefs((out / "log").string(), r1, StudentRobot::kViewRadius)) {
      std::printf("%s's own localisation (3 cm / -2 cm off, 5 mm noise) against birdseye:\n%s", r1.c_str(), b->markdown.c_str());
      std::ofstream(out / "selfloc.md") << b->markdown;
      summary["belief"] = BeliefJson(*b, StudentRobot::kDx, StudentRobot::kDy, student.phantoms());
    }
  } catch (const std::exception& e) {
    BE_LOG_WARN("birdseye-demo: could not evaluate the beliefs: {}", e.what());
  }
  std::ofstream(out / "summary.json") << summary.dump(2) << "\n";
  std::printf("hand-overs %llu, duplicate tracks %llu (in %llu world states), tracks lost while driving %llu\n",
              static_cast<unsigned long long>(score.handovers), static_cast<unsigned long long>(score.duplicate_states),
              static_cast<unsigned long long>(score.world_states), static_cast<unsigned long long>(score.tracks_lost_during_run));
  PrintZoneFrames(score, frames);
  std::printf("log: %s\nsummary: %s\n", logs.empty() ? "(none)" : logs.front().c_str(), (out / "summary.json").c_str());
  return Passed(score, o.zones) ? 0 : 1;
}

}  // namespace birdseye::demo
