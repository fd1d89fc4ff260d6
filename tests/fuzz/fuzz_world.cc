// Fuzz target: a simulated world file (sim::LoadWorldOptions).
#include <exception>

#include "sim/world.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const birdseye::fuzz::MemoryFile file(data, size);
  try {
    birdseye::sim::LoadWorldOptions(file.path());
  } catch (const std::exception&) {
  }
  return 0;
}
