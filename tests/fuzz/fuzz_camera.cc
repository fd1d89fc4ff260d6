// Fuzz target: a camera file (geometry::LoadCamera).
#include "core/geometry/camera_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  birdseye::fuzz::LoadEach(data, size, [](const std::string& path) { birdseye::geometry::LoadCamera(path); });
  return 0;
}
