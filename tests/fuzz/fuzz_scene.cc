// Fuzz target: a simulated zone's scene file (sim::LoadSceneOptions) and the kind of a sim: file.
#include "sim/scene.h"
#include "sim/world.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace sim = birdseye::sim;
  birdseye::fuzz::LoadEach(data, size, [](const std::string& path) { sim::LoadSimFileKind(path); },
                           [](const std::string& path) { sim::LoadSceneOptions(path); });
  return 0;
}
