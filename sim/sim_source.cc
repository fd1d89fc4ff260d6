#include "sim/sim_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>
#include <utility>
#include <vector>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/world.h"

namespace birdseye::sim {
namespace {

using node::FrameSource;
using node::SourceResult;
using util::ConfigError;

// A simulated zone. File-like by default (every frame in order, sim timestamps); with live=1 it
// behaves as a camera: frames at the scene's rate on the wall clock, the world rendered at the
// moment of capture, frames it was too slow for skipped and counted as dropped. The scene's
// bumps move the camera: from a bump's time on, frames are rendered from the bumped pose.
class SimSource : public FrameSource {
 public:
  using Robots = std::function<std::vector<RobotState>(double)>;
  SimSource(ZoneScene scene, Robots robots, int frames, bool live, int64_t start_ns, const std::string& path)
      : scene_(std::move(scene)),
        renderer_(std::make_unique<ZoneRenderer>(scene_.camera, scene_.polygon_from_camera, scene_.layout, scene_.options.render)),
        robots_(std::move(robots)), frames_(frames), live_(live), path_(path), start_ns_(start_ns) {}
  SourceResult Next() override {
    SourceResult r;
    if (frames_ >= 0 && static_cast<int>(seq_) >= frames_) return r;
    const double period = 1.0 / scene_.options.fps;
    double t = seq_ * period;
    if (live_) {
      if (start_ns_ == 0) start_ns_ = util::WallNs();
      // The next frame slot not yet past; slots missed while rendering are dropped.
      const double now = (util::WallNs() - start_ns_) * 1e-9;  // negative before the start
      const double next = std::max(0.0, std::ceil(now / period - 1e-9));
      uint64_t slot = static_cast<uint64_t>(next);
      if (slot < seq_) slot = seq_;
      dropped_ += slot - seq_;
      seq_ = slot;
      if (frames_ >= 0 && static_cast<int>(seq_) >= frames_) return r;
      t = seq_ * period;
      // A camera hands a frame over once its last row is read out, after its exposure.
      const double read_s = scene_.camera.readout_time_s + scene_.options.render.exposure_s;
      const int64_t due = start_ns_ + static_cast<int64_t>((t + read_s) * 1e9);
      const int64_t wait = due - util::WallNs();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    }
    if (const size_t bumps = BumpsBefore(scene_.options.bumps, t); bumps != bumps_applied_) {
      // The camera was knocked: the floor is drawn again from the new pose (once per bump).
      bumps_applied_ = bumps;
      const geometry::Isometry3 pose = TruePoseAt(scene_, t);
      BE_LOG_INFO("sim: camera bumped at t = {:.3f} s (bump {} of {}): centre now ({:.4f}, {:.4f}, {:.4f}) m", t, bumps,
                  scene_.options.bumps.size(), pose.translation().x(), pose.translation().y(), pose.translation().z());
      renderer_ = std::make_unique<ZoneRenderer>(scene_.camera, pose, scene_.layout, scene_.options.render);
    }
    r.status = SourceResult::Status::kFrame;
    // The timing contract: t is the start of row 0's exposure; later rows (a rolling shutter) and
    // the exposure are rendered at their own instants.
    r.frame.gray = renderer_->Render(robots_, t, seq_);
    r.frame.seq = seq_;
    r.frame.t_capture_ns = live_ ? start_ns_ + static_cast<int64_t>(t * 1e9) : static_cast<int64_t>(t * 1e9);
    r.frame.exposure_s = scene_.options.render.exposure_s;
    r.frame.source = "sim#" + std::to_string(seq_);
    ++seq_;
    return r;
  }
  bool live() const override { return live_; }
  uint64_t dropped() const override { return dropped_; }
  std::string Describe() const override { return "sim:" + path_ + (live_ ? " (live)" : ""); }

 private:
  ZoneScene scene_;
  std::unique_ptr<ZoneRenderer> renderer_;
  size_t bumps_applied_ = 0;  // bumps the renderer's pose holds
  Robots robots_;
  int frames_;
  bool live_;
  std::string path_;
  uint64_t seq_ = 0, dropped_ = 0;
  int64_t start_ns_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> OpenSimSource(const std::string& text, const node::SourceSpec& spec, const node::SourceOptions& options) {
  const node::SimSettings sim = node::ParseSimSettings(spec);
  if (LoadSimFileKind(sim.scene_path) == SimFileKind::kWorld) {
    auto world = std::make_shared<World>(MakeWorld(LoadWorldOptions(sim.scene_path)));
    size_t index = world->cameras.size();
    for (size_t i = 0; i < world->cameras.size(); ++i) {
      if (world->cameras[i].name == sim.zone) index = i;
    }
    if (index == world->cameras.size()) {
      throw ConfigError(text, "zone", "a world source needs zone=NAME of one of its " + std::to_string(world->cameras.size()) + " cameras (zone1..)");
    }
    BE_LOG_INFO("sim: world {}, camera {} of {}", sim.scene_path, sim.zone, world->cameras.size());
    return std::make_unique<SimSource>(CameraScene(*world, index), [world](double t) { return WorldRobotsAt(*world, t); },
                                       sim.frames, sim.live, sim.start_ns, sim.scene_path);
  }
  if (!sim.zone.empty()) throw ConfigError(text, "zone", "only a world file (kind: world) has zones");
  auto scene = MakeZoneScene(LoadSceneOptions(sim.scene_path));
  BE_LOG_INFO("sim: zone scene {}, {} robots", sim.scene_path, scene.options.robots);
  auto robots = [scene](double t) { return RobotsAt(scene, t); };
  return std::make_unique<SimSource>(scene, robots, sim.frames, sim.live, sim.start_ns, sim.scene_path);
}

}  // namespace birdseye::sim

extern "C" __attribute__((visibility("default"))) const birdseye::node::SourcePluginV1* birdseye_source_plugin_v1() {
  static const birdseye::node::SourcePluginV1 plugin{birdseye::node::kSourcePluginAbiV1, "sim", &birdseye::sim::OpenSimSource};
  return &plugin;
}
