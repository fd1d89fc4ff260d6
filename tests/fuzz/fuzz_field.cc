// Fuzz target: a field file (field::LoadFieldLayout, both ways of treating unsurveyed tags).
#include <exception>

#include "core/field/field_layout.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace field = birdseye::field;
  const birdseye::fuzz::MemoryFile file(data, size);
  for (const auto unsurveyed : {field::Unsurveyed::kRefuse, field::Unsurveyed::kAllow}) {
    try {
      field::LoadFieldLayout(file.path(), unsurveyed);
    } catch (const std::exception&) {
    }
  }
  return 0;
}
