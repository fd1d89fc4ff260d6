// Fuzz target: a zone file's text (vision::ParseZone). Refusals are exceptions; a crash, a
// sanitizer finding or a hang is a bug.
#include <exception>

#include "core/vision/zone.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    birdseye::vision::ParseZone(birdseye::fuzz::Bytes(data, size), "fuzz.yaml");
  } catch (const std::exception&) {
  }
  return 0;
}
