#include "tests/real_data.h"

#include <cstdlib>
#include <filesystem>

namespace birdseye::testing_util {

std::string RealDataDir() {
  for (const char* p : {"../shared/data/real", "../../shared/data/real"}) {
    if (std::filesystem::is_directory(p)) return std::filesystem::canonical(p).string();
  }
  return "";
}

bool RealDataRequired() {
  const char* v = std::getenv("BIRDSEYE_REQUIRE_REAL_DATA");
  return v != nullptr && std::string(v) != "" && std::string(v) != "0";
}

}  // namespace birdseye::testing_util
