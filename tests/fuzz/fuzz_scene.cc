// Fuzz target: a simulated zone's scene file (sim::LoadSceneOptions) and the kind of a sim: file.
#include <exception>

#include "sim/scene.h"
#include "sim/world.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace sim = birdseye::sim;
  const birdseye::fuzz::MemoryFile file(data, size);
  try {
    sim::LoadSimFileKind(file.path());
  } catch (const std::exception&) {
  }
  try {
    sim::LoadSceneOptions(file.path());
  } catch (const std::exception&) {
  }
  return 0;
}
