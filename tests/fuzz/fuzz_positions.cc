// Fuzz target: a surveyed positions file (eval::LoadPositions, CSV).
#include <exception>

#include "eval/static_eval.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const birdseye::fuzz::MemoryFile file(data, size);
  try {
    birdseye::eval::LoadPositions(file.path());
  } catch (const std::exception&) {
  }
  return 0;
}
