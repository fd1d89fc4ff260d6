// Fuzz target: a camera file (geometry::LoadCamera).
#include <exception>

#include "core/geometry/camera_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const birdseye::fuzz::MemoryFile file(data, size);
  try {
    birdseye::geometry::LoadCamera(file.path());
  } catch (const std::exception&) {
  }
  return 0;
}
