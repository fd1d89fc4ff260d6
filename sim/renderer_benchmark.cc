// Rendering cost of the real-camera effects against the ideal camera, in one run: the same
// 1280x720 zone with three robots at 1.8 m/s, frames rendered as the ideal global-shutter camera
// (today's renderer), with a 25 ms rolling shutter, with a 4 ms exposure (motion blur, automatic
// sub-samples), with both, and as the demo's Pi-like camera (both, JPEG 90, gain noise,
// vignetting). Cases alternate frame by frame so machine drift falls on all; prints ms per frame
// and the ratio to the ideal camera.
// Usage: sim_renderer_benchmark [FRAMES=20] [SUPERSAMPLE=4]
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "core/util/clock.h"
#include "sim/renderer.h"
#include "sim/scene.h"

int main(int argc, char** argv) {
  using namespace birdseye;
  const int frames = argc > 1 ? std::atoi(argv[1]) : 20;
  const int supersample = argc > 2 ? std::atoi(argv[2]) : 4;
  struct Case {
    std::string name;
    double readout_s, exposure_s;
    bool pi;
    double total_ms = 0;
    int samples = 0;
  };
  std::vector<Case> cases = {{"ideal", 0, 0, false}, {"rolling 25 ms", 0.025, 0, false}, {"exposure 4 ms", 0, 0.004, false},
                             {"rolling + exposure", 0.025, 0.004, false}, {"pi camera", 0.025, 0.004, true}};
  std::vector<sim::ZoneScene> scenes;
  std::vector<std::unique_ptr<sim::ZoneRenderer>> renderers;
  for (const auto& c : cases) {
    sim::ZoneSceneOptions o;
    o.robots = 3;
    o.max_speed = 1.8;
    o.readout_time_s = c.readout_s;
    o.render.supersample = supersample;
    o.render.exposure_s = c.exposure_s;
    if (c.pi) {
      o.render.jpeg_quality = 90;
      o.render.gain = 2;
      o.render.vignetting = 0.3;
    }
    scenes.push_back(sim::MakeZoneScene(o));
    const auto& s = scenes.back();
    renderers.push_back(std::make_unique<sim::ZoneRenderer>(s.camera, s.polygon_from_camera, s.layout, s.options.render));
  }
  for (int f = 0; f < frames; ++f) {
    const double t = 0.37 * f;
    for (size_t i = 0; i < cases.size(); ++i) {
      const auto robots = [&scene = scenes[i]](double at) { return sim::RobotsAt(scene, at); };
      const int64_t start = util::MonotonicNs();
      const cv::Mat frame = renderers[i]->Render(robots, t, f);
      cases[i].total_ms += (util::MonotonicNs() - start) * 1e-6;
      cases[i].samples += renderers[i]->ExposureSamples(robots, t);
    }
  }
  std::printf("1280x720, 3 robots up to 1.8 m/s, supersample %d, %d frames each\n", supersample, frames);
  std::printf("%-20s %12s %10s %14s\n", "camera", "ms/frame", "x ideal", "exposure samples");
  for (const auto& c : cases) {
    std::printf("%-20s %12.1f %10.2f %14.1f\n", c.name.c_str(), c.total_ms / frames, c.total_ms / cases[0].total_ms,
                double(c.samples) / frames);
  }
  return 0;
}
