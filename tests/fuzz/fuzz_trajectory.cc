// Fuzz target: a trajectory file's text, TUM or CSV (geometry::ParseTrajectory), and
// interpolation along whatever it held.
#include <exception>

#include "core/geometry/trajectory.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace geometry = birdseye::geometry;
  try {
    const auto trajectory = geometry::ParseTrajectory(birdseye::fuzz::Bytes(data, size), "fuzz.tum");
    if (!trajectory.empty()) {
      const double t0 = trajectory.front().t, t1 = trajectory.back().t;
      for (double f : {0.0, 0.25, 0.5, 1.0}) geometry::Interpolate(trajectory, t0 + f * (t1 - t0), 1.0);
    }
  } catch (const std::exception&) {
  }
  return 0;
}
