// Node pipeline versus plain libapriltag detection on the same simulated frames (1280x720 and
// 1920x1080, same detector settings). Prints each time and the ratio pipeline / plain; the
// target is <= 1.03: corner refinement and mapping must cost next to nothing beside detection.
#include <cstdio>
#include <map>
#include <vector>

#include <benchmark/benchmark.h>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

#include "core/pipeline/zone_pipeline.h"
#include "sim/scene.h"

namespace {

using namespace birdseye;

struct Set {
  sim::ZoneScene scene;
  std::vector<cv::Mat> frames;
};

const Set& Frames(int width) {
  static std::map<int, Set> sets;
  auto it = sets.find(width);
  if (it != sets.end()) return it->second;
  sim::ZoneSceneOptions o;
  o.width = width;
  o.height = width * 9 / 16;
  o.robots = 6;
  o.render.noise_sigma = 1.5;
  o.render.blur_sigma_px = 0.6;
  o.render.supersample = 2;
  Set s{sim::MakeZoneScene(o), {}};
  const sim::ZoneRenderer renderer(s.scene.camera, s.scene.polygon_from_camera, s.scene.layout, o.render);
  for (int f = 0; f < 8; ++f) s.frames.push_back(renderer.Render(sim::RobotsAt(s.scene, f * 0.4), f));
  return sets.emplace(width, std::move(s)).first->second;
}

void PlainLibapriltag(benchmark::State& state, int width, double decimate) {
  const Set& set = Frames(width);
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family_bits(td, family, 1);
  td->quad_decimate = static_cast<float>(decimate);
  td->nthreads = 1;
  size_t i = 0, tags = 0;
  for (auto _ : state) {
    const cv::Mat& m = set.frames[i++ % set.frames.size()];
    image_u8_t im{m.cols, m.rows, static_cast<int32_t>(m.step[0]), m.data};
    zarray_t* d = apriltag_detector_detect(td, &im);
    tags += zarray_size(d);
    apriltag_detections_destroy(d);
  }
  state.counters["tags_per_frame"] = static_cast<double>(tags) / state.iterations();
  apriltag_detector_destroy(td);
  tag36h11_destroy(family);
}

void NodePipeline(benchmark::State& state, int width, double decimate) {
  const Set& set = Frames(width);
  vision::Zone zone;
  zone.camera = set.scene.camera;
  zone.polygon_from_camera = set.scene.polygon_from_camera;
  pipeline::ZonePipelineOptions options;
  options.detector.decimate = decimate;
  options.detector.threads = 1;
  options.detector.min_decision_margin = 0;
  pipeline::ZonePipeline pipe(zone, set.scene.layout, options);
  size_t i = 0, robots = 0;
  double map_ms = 0;
  for (auto _ : state) {
    pipeline::Frame f;
    f.gray = set.frames[i % set.frames.size()];
    f.seq = i++;
    const auto r = pipe.Feed(f);
    robots += r.robots.size();
    map_ms += r.map_ms;
  }
  state.counters["robots_per_frame"] = static_cast<double>(robots) / state.iterations();
  state.counters["map_ms"] = map_ms / state.iterations();
}

// Captures mean real time per benchmark to print the ratios after the run.
class Reporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      std::string name = r.benchmark_name();
      name = name.substr(0, name.find("/min_time"));
      times[name] = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> times;
};

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::pair<int, double>> cases = {{1280, 1.0}, {1280, 2.0}, {1920, 1.0}, {1920, 2.0}};
  for (const auto& [w, d] : cases) {
    const std::string suffix = std::to_string(w) + "x" + std::to_string(w * 9 / 16) + "/decimate" + std::to_string(int(d));
    benchmark::RegisterBenchmark(("plain_libapriltag/" + suffix).c_str(), PlainLibapriltag, w, d)->Unit(benchmark::kMillisecond)->MinTime(2.0);
    benchmark::RegisterBenchmark(("node_pipeline/" + suffix).c_str(), NodePipeline, w, d)->Unit(benchmark::kMillisecond)->MinTime(2.0);
  }
  benchmark::Initialize(&argc, argv);
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\nratio node_pipeline / plain_libapriltag (target <= 1.03):\n");
  for (const auto& [w, d] : cases) {
    const std::string suffix = std::to_string(w) + "x" + std::to_string(w * 9 / 16) + "/decimate" + std::to_string(int(d));
    const auto a = reporter.times.find("node_pipeline/" + suffix), b = reporter.times.find("plain_libapriltag/" + suffix);
    if (a != reporter.times.end() && b != reporter.times.end()) {
      std::printf("  %-24s %.3f  (%.2f ms vs %.2f ms)\n", suffix.c_str(), a->second / b->second, a->second, b->second);
    }
  }
  benchmark::Shutdown();
  return 0;
}
