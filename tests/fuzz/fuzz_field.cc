// Fuzz target: a field file (field::LoadFieldLayout, both ways of treating unsurveyed tags).
#include "core/field/field_layout.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace field = birdseye::field;
  birdseye::fuzz::LoadEach(data, size, [](const std::string& path) { field::LoadFieldLayout(path, field::Unsurveyed::kRefuse); },
                           [](const std::string& path) { field::LoadFieldLayout(path, field::Unsurveyed::kAllow); });
  return 0;
}
