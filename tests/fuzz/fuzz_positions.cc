// Fuzz target: a surveyed positions file (eval::LoadPositions, CSV).
#include "eval/static_eval.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  birdseye::fuzz::LoadEach(data, size, [](const std::string& path) { birdseye::eval::LoadPositions(path); });
  return 0;
}
