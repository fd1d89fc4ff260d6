// Fuzz target: a recording's bytes (record::ParseMcap, with and without keeping messages).
#include "core/record/mcap.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = birdseye::fuzz::Bytes(data, size);
  birdseye::record::ParseMcap(bytes, true);
  birdseye::record::ParseMcap(bytes, false);
  return 0;
}
