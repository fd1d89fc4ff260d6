#pragma once
// Scoring the pipeline on simulated scenes against the simulator's truth, for the golden and
// end-to-end tests.
#include <string>
#include <vector>

#include "core/pipeline/zone_pipeline.h"
#include "sim/scene.h"

namespace birdseye::testing_util {

// Position and yaw errors of pipeline results against the simulator's truth.
struct ErrorStats {
  int truth = 0;        // robot poses in view (tag wholly inside the image)
  int detected = 0;     // of those, detected
  double mean_mm = 0, p95_mm = 0, max_mm = 0;
  double mean_yaw_deg = 0;
};

// The zone of a scene as the simulator knows it (true camera and pose).
vision::Zone TrueZone(const sim::ZoneScene& scene);

// Renders `frames` frames of the scene (robots moving at the scene's fps), runs the pipeline on
// each and compares with truth.
ErrorStats MeasureScene(const sim::ZoneScene& scene, const vision::Zone& zone,
                        const pipeline::ZonePipelineOptions& options, int frames);

}  // namespace birdseye::testing_util
