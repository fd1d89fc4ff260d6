#include "tests/scene_scoring.h"

#include <cmath>

#include "core/util/statistics.h"

namespace birdseye::testing_util {

vision::Zone TrueZone(const sim::ZoneScene& scene) {
  vision::Zone z;
  z.name = "true";
  z.camera = scene.camera;
  z.polygon_from_camera = scene.polygon_from_camera;
  return z;
}

ErrorStats MeasureScene(const sim::ZoneScene& scene, const vision::Zone& zone,
                        const pipeline::ZonePipelineOptions& options, int frames) {
  const sim::ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, scene.options.render);
  pipeline::ZonePipeline pipe(zone, scene.layout, options);
  std::vector<double> errors;
  double yaw_sum = 0;
  ErrorStats stats;
  for (int f = 0; f < frames; ++f) {
    const double t = f / scene.options.fps;
    const auto robots = sim::RobotsAt(scene, t);
    pipeline::Frame frame;
    frame.gray = renderer.Render(robots, f);
    frame.seq = f;
    const auto result = pipe.Feed(frame);
    for (const auto& truth : robots) {
      if (!sim::TagInView(scene, truth)) continue;
      ++stats.truth;
      for (const auto& d : result.robots) {
        if (d.robot != truth.name) continue;
        ++stats.detected;
        errors.push_back(1000 * std::hypot(d.pose.x - truth.x, d.pose.y - truth.y));
        yaw_sum += std::abs(geometry::WrapAngle(d.pose.yaw - truth.yaw)) * 180 / M_PI;
      }
    }
  }
  const util::Summary summary = util::Summarise(errors);
  stats.mean_mm = summary.mean;
  stats.p95_mm = util::Percentile(errors, 0.95);
  stats.max_mm = summary.max;
  if (!errors.empty()) stats.mean_yaw_deg = yaw_sum / errors.size();
  return stats;
}

}  // namespace birdseye::testing_util
