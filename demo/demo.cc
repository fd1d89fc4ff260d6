#include "demo/demo.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <zmq.hpp>

#include "aggregator/belief_client.h"
#include "calib/zone_calib.h"
#include "core/geometry/camera_io.h"
#include "core/geometry/polyline.h"
#include "core/util/logging.h"
#include "core/vision/zone.h"
#include "core/wire/wire.h"
#include "eval/inputs.h"
#include "eval/objects.h"
#include "eval/selfloc.h"
#include "sim/world.h"
#include "core/util/clock.h"

extern char** environ;

namespace birdseye::demo {
namespace {

namespace fs = std::filesystem;

pid_t Spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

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

struct RobotScore {
  std::vector<double> errors_mm;
  std::vector<double> yaw_errors_deg;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

}  // namespace

bool DemoOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (!(seconds > 0 && seconds <= 3600)) return fail("--seconds must be within (0, 3600]");
  if (zones < 1 || zones > 16) return fail("--zones must be 1..16");
  if (robots < 1 || robots > 10) return fail("--robots must be 1..10");
  if (!(fps > 0 && fps <= 60)) return fail("--fps must be within (0, 60]");
  return true;
}

int RunDemo(const DemoOptions& o) {
  std::string why;
  if (!o.Check(&why)) {
    std::fprintf(stderr, "birdseye-demo: error: %s\n", why.c_str());
    return 2;
  }
  const std::string node_bin = FindProgram(o.bin_dir, "node", "birdseye-node");
  const std::string agg_bin = FindProgram(o.bin_dir, "aggregator", "birdseye-aggregator");
  if (node_bin.empty() || agg_bin.empty()) {
    std::fprintf(stderr, "birdseye-demo: error: cannot find birdseye-node and birdseye-aggregator (give --bin-dir)\n");
    return 2;
  }
  const fs::path out(o.out);
  fs::remove_all(out / "log");
  fs::create_directories(out);

  // The world: a grid of cameras as close to square as the zone count allows.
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
  const sim::World world = sim::MakeWorld(wo);
  sim::SaveWorldOptions((out / "world.yaml").string(), wo);
  field::SaveFieldLayout((out / "field.yaml").string(), world.layout);
  std::printf("world: %.1f x %.1f m, %d zones (%d x %d), %d robots, %dx%d at %.0f fps\n", world.layout.width,
              world.layout.length, o.zones, wo.zones_x, wo.zones_y, o.robots, o.width, o.height, o.fps);

  // Register every zone from a floor view, as birdseye-calib zone does.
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
    const auto z = calib::CalibrateZone(cam.camera, world.layout, floor, zo, &why);
    if (!z) {
      std::fprintf(stderr, "birdseye-demo: error: %s: zone registration failed: %s\n", cam.name.c_str(), why.c_str());
      return 1;
    }
    vision::SaveZone((dir / "zone.yaml").string(), z->zone);
    std::printf("  %s: %zu floor tags, registration RMS %.3f px\n", cam.name.c_str(), z->zone.tags_used.size(), z->zone.residual_px);
  }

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
  const pid_t agg = Spawn({agg_bin, "--field", (out / "field.yaml").string(), "--listen", ingest, "--publish", pub, "--clock", clock,
                           "--record", (out / "log").string(), "--seconds", std::to_string(o.seconds + lead_s + 3),
                           "--log-level", "warn"},
                          (out / "aggregator.log").string());
  if (agg < 0) {
    std::fprintf(stderr, "birdseye-demo: error: cannot start %s\n", agg_bin.c_str());
    return 2;
  }
  const int64_t start_ns = util::WallNs() + static_cast<int64_t>(lead_s * 1e9);
  const int frames = static_cast<int>(o.seconds * o.fps);
  std::vector<pid_t> nodes;
  for (const auto& cam : world.cameras) {
    const std::string source = "sim:" + (out / "world.yaml").string() + "?zone=" + cam.name + "&live=1&start=" +
                               std::to_string(start_ns) + "&frames=" + std::to_string(frames);
    nodes.push_back(Spawn({node_bin, "--zone", (out / cam.name / "zone.yaml").string(), "--field", (out / "field.yaml").string(),
                           "--source", source, "--aggregator", ingest, "--node-id", cam.name, "--output", "", "--decimate", "2", "--log-level", "warn"},
                          (out / cam.name / "node.log").string()));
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
    viewer = Spawn(args, (out / "viewer.log").string());
    std::printf("viewer: %s (close it any time; replay later with birdseye-viewer --field %s --replay %s)\n",
                viewer > 0 ? "opened" : "could not start", (out / "field.yaml").c_str(), (out / "log").c_str());
  }
  // Watch the world like a viewer or a robot would.
  zmq::context_t ctx;
  zmq::socket_t sub(ctx, zmq::socket_type::sub);
  sub.set(zmq::sockopt::linger, 0);
  sub.set(zmq::sockopt::subscribe, "");
  sub.connect(pub);
  std::map<std::string, RobotScore> scores;
  uint64_t handovers = 0, worlds = 0, duplicate_states = 0, lost_during_run = 0;
  std::map<std::string, uint64_t> crossings, region_visits;  // by robot, from the aggregator's events
  std::map<std::string, uint64_t> zone_frames;
  messages::WorldState last;
  const int64_t end_ns = start_ns + static_cast<int64_t>((o.seconds + 1.0) * 1e9);
  int64_t next_print = start_ns;
  const bool tty = isatty(1);
  // r1 is a student's robot that localises itself 3 cm off in x and -2 cm in y with 5 mm noise,
  // and reports the robots it sees within 2 m (2 cm noise, each missed one time in ten) and now
  // and then a ball that is not there: its beliefs go to the aggregator like a real robot's.
  aggregator::BeliefSender belief_sender(ingest);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int64_t next_belief = start_ns;
  int phantoms = 0;
  const double kBeliefDx = 0.03, kBeliefDy = -0.02;
  while (util::WallNs() < end_ns) {
    if (const int64_t now = util::WallNs(); now >= next_belief && now < start_ns + static_cast<int64_t>(o.seconds * 1e9)) {
      next_belief = now + 50'000'000;  // 20 Hz
      const auto truth = sim::WorldRobotsAt(world, (now - start_ns) * 1e-9);
      messages::Belief b;
      b.robot = truth.at(0).name;
      b.t_ns = now;
      b.has_pose = true;
      b.x = truth[0].x + kBeliefDx + 0.005 * noise(rng);
      b.y = truth[0].y + kBeliefDy + 0.005 * noise(rng);
      b.yaw = truth[0].yaw + 0.01 * noise(rng);
      for (size_t k = 1; k < truth.size(); ++k) {
        if (std::hypot(truth[k].x - truth[0].x, truth[k].y - truth[0].y) > 2.0 || unit(rng) < 0.1) continue;
        b.objects.push_back({truth[k].name, truth[k].x + 0.02 * noise(rng), truth[k].y + 0.02 * noise(rng)});
      }
      if (unit(rng) < 0.05) {
        b.objects.push_back({"ball", truth[0].x + 1.0, truth[0].y + 1.0});  // nothing there
        ++phantoms;
      }
      belief_sender.Send(b);
    }
    zmq::message_t topic, body;
    if (!sub.recv(topic, zmq::recv_flags::dontwait)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    } else if (topic.more() && sub.recv(body, zmq::recv_flags::dontwait)) {
      const std::string t = topic.to_string();
      if (t == wire::kTopicTrack) {
        // Tracks just updated by a zone frame: score against the truth at their time.
        if (const auto w = wire::DecodeWorldState(body.to_string(), &why)) {
          const auto truth = sim::WorldRobotsAt(world, (w->t_ns - start_ns) * 1e-9);
          for (const auto& tr : w->tracks) {
            if (tr.state != messages::TrackState::kConfirmed || w->t_ns < start_ns) continue;
            for (const auto& r : truth) {
              if (r.name != tr.robot) continue;
              scores[tr.robot].errors_mm.push_back(1000 * std::hypot(tr.x - r.x, tr.y - r.y));
              scores[tr.robot].yaw_errors_deg.push_back(std::abs(std::remainder(tr.yaw - r.yaw, 2 * M_PI)) * 180 / M_PI);
            }
          }
        }
      } else if (t == wire::kTopicWorld) {
        if (const auto w = wire::DecodeWorldState(body.to_string(), &why)) {
          ++worlds;
          std::set<std::string> names;
          for (const auto& tr : w->tracks) names.insert(tr.robot);
          if (names.size() != w->tracks.size() || static_cast<int>(w->tracks.size()) > o.robots) ++duplicate_states;
          for (const auto& z : w->zones) zone_frames[z.node_id] = z.frames;
          last = *w;
        }
      } else if (t == wire::kTopicEvent) {
        if (const auto e = wire::DecodeEvent(body.to_string(), &why)) {
          handovers += e->kind == messages::EventKind::kHandover;
          const bool in_run = e->t_ns >= start_ns && e->t_ns < start_ns + static_cast<int64_t>(o.seconds * 1e9);
          if (in_run && e->kind == messages::EventKind::kLineCross) ++crossings[e->subject];
          if (in_run && e->kind == messages::EventKind::kRegionEnter) ++region_visits[e->subject];
          // A track lost while the robots drive is a break in its continuity.
          lost_during_run += e->kind == messages::EventKind::kTrackLost && e->t_ns > start_ns && e->t_ns < start_ns + static_cast<int64_t>(o.seconds * 1e9);
        }
      }
    }
    const int64_t now = util::WallNs();
    if (now >= next_print) {
      next_print = now + (tty ? 1'000'000'000 : 5'000'000'000);  // a log file gets a line every 5 s
      int confirmed = 0, fresh = 0;
      for (const auto& tr : last.tracks) confirmed += tr.state == messages::TrackState::kConfirmed;
      for (const auto& z : last.zones) fresh += !z.stale;
      std::vector<double> all;
      for (const auto& [n, s] : scores) all.insert(all.end(), s.errors_mm.begin(), s.errors_mm.end());
      double mean = 0;
      for (double e : all) mean += e / all.size();
      std::printf("%s  t=%5.1f s  tracks %d/%d confirmed  zones %d/%d fresh  mean error %.2f mm  hand-overs %llu   %s", tty ? "\r" : "",
                  std::max(0.0, (now - start_ns) * 1e-9), confirmed, o.robots, fresh, o.zones, mean,
                  static_cast<unsigned long long>(handovers), tty ? "" : "\n");
      std::fflush(stdout);
    }
  }
  std::printf("\n");
  for (pid_t p : nodes) {
    int status;
    for (int k = 0; k < 100 && waitpid(p, &status, WNOHANG) == 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    kill(p, SIGTERM);
    waitpid(p, &status, 0);
  }
  if (viewer > 0) {
    kill(viewer, SIGTERM);
    waitpid(viewer, nullptr, 0);
  }
  kill(agg, SIGTERM);
  int agg_status;
  waitpid(agg, &agg_status, 0);

  nlohmann::json summary{{"robots", nlohmann::json::object()}, {"zones", nlohmann::json::object()}};
  std::printf("%-6s %8s %10s %10s %10s %12s\n", "robot", "samples", "mean_mm", "p95_mm", "max_mm", "mean_yaw_deg");
  for (const auto& robot : world.layout.robots) {
    const auto& e = scores[robot.name].errors_mm;
    double mean = 0;
    for (double v : e) mean += v / e.size();
    const double p95 = Percentile(e, 0.95), mx = Percentile(e, 1.0);
    double yaw = 0;
    for (double v : scores[robot.name].yaw_errors_deg) yaw += v / scores[robot.name].yaw_errors_deg.size();
    std::printf("%-6s %8zu %10.3f %10.3f %10.3f %12.3f\n", robot.name.c_str(), e.size(), mean, p95, mx, yaw);
    summary["robots"][robot.name] = {{"samples", e.size()}, {"mean_mm", mean}, {"p95_mm", p95}, {"max_mm", mx}, {"mean_yaw_deg", yaw}};
  }
  for (const auto& [z, n] : zone_frames) summary["zones"][z] = {{"frames", n}};
  // Field events against the truth: crossings of the finish line by the true paths (every 5 ms).
  std::printf("%-6s %18s %18s %14s\n", "robot", "finish crossings", "expected (truth)", "corner visits");
  for (const auto& robot : world.layout.robots) {
    int expected = 0;
    sim::RobotState prev{};
    for (int k = 0; k * 0.005 <= o.seconds; ++k) {
      for (const auto& r : sim::WorldRobotsAt(world, k * 0.005)) {
        if (r.name != robot.name) continue;
        const auto& line = world.layout.lines.at(0);
        if (k > 0 && geometry::SegmentsCross({prev.x, prev.y}, {r.x, r.y}, line.a, line.b, nullptr, nullptr)) ++expected;
        prev = r;
      }
    }
    std::printf("%-6s %18llu %18d %14llu\n", robot.name.c_str(), static_cast<unsigned long long>(crossings[robot.name]), expected,
                static_cast<unsigned long long>(region_visits[robot.name]));
    summary["robots"][robot.name]["finish_crossings"] = crossings[robot.name];
    summary["robots"][robot.name]["finish_crossings_truth"] = expected;
    summary["robots"][robot.name]["corner_visits"] = region_visits[robot.name];
  }
  std::vector<std::string> logs;
  for (const auto& f : fs::directory_iterator(out / "log")) logs.push_back(f.path().string());
  std::sort(logs.begin(), logs.end());
  summary["handovers"] = handovers;
  summary["duplicates"] = duplicate_states;
  summary["tracks_lost_during_run"] = lost_during_run;
  summary["world_states"] = worlds;
  summary["logs"] = logs;
  // Evaluate r1's beliefs against the recorded ground truth, as a class would afterwards.
  try {
    const auto rec = eval::LoadRecording((out / "log").string());
    const std::string r1 = world.layout.robots.at(0).name;
    if (rec.belief.count(r1) && rec.truth.count(r1)) {
      const auto self = eval::EvaluateSelfloc(r1, rec.truth.at(r1), rec.belief.at(r1), {});
      std::vector<eval::ObjectResult> objects;
      if (rec.objects.count(r1)) {
        eval::ObjectOptions oo;
        oo.view_radius_m = 2.0;
        objects.push_back(eval::EvaluateObjects(r1, rec.objects.at(r1), rec.truth, oo));
      }
      const std::string md = eval::SelflocMarkdown({self}) + (objects.empty() ? "" : "\n" + eval::ObjectsMarkdown(objects, 0.3));
      std::printf("%s's own localisation (3 cm / -2 cm off, 5 mm noise) against birdseye:\n%s", r1.c_str(), md.c_str());
      std::ofstream(out / "selfloc.md") << md;
      summary["belief"] = {{"robot", r1},
                           {"poses", self.matched},
                           {"ape_mean_mm", 1000 * self.position_m.mean},
                           {"bias_x_mm", 1000 * self.bias_x_m},
                           {"bias_y_mm", 1000 * self.bias_y_m},
                           {"injected_x_mm", 1000 * kBeliefDx},
                           {"injected_y_mm", 1000 * kBeliefDy},
                           {"phantoms_sent", phantoms}};
      if (!objects.empty()) {
        summary["belief"]["hallucinations"] = objects[0].hallucinations;
        summary["belief"]["oversight_rate"] = objects[0].OversightRate();
        summary["belief"]["matched_error_mm"] = 1000 * objects[0].match_error_m.mean;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warning: could not evaluate the beliefs: %s\n", e.what());
  }
  std::ofstream(out / "summary.json") << summary.dump(2) << "\n";
  std::printf("hand-overs %llu, duplicate tracks %llu (in %llu world states), tracks lost while driving %llu\n",
              static_cast<unsigned long long>(handovers), static_cast<unsigned long long>(duplicate_states),
              static_cast<unsigned long long>(worlds), static_cast<unsigned long long>(lost_during_run));
  std::printf("frames per zone:");
  for (const auto& [z, n] : zone_frames) std::printf(" %s %llu", z.c_str(), static_cast<unsigned long long>(n));
  std::printf("\nlog: %s\nsummary: %s\n", logs.empty() ? "(none)" : logs.front().c_str(), (out / "summary.json").c_str());
  const bool ok = duplicate_states == 0 && static_cast<int>(zone_frames.size()) == o.zones && worlds > 0;
  return ok ? 0 : 1;
}

}  // namespace birdseye::demo
