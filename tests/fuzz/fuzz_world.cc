// Fuzz target: a simulated world file (sim::LoadWorldOptions).
#include "sim/world.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  birdseye::fuzz::LoadEach(data, size, [](const std::string& path) { birdseye::sim::LoadWorldOptions(path); });
  return 0;
}
