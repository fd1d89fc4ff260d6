#pragma once
// Where the real-data golden files are (../shared/data/real, see its README), and whether their
// absence is a failure: CI always has them, so .ci/run sets BIRDSEYE_REQUIRE_REAL_DATA=1 and a
// missing folder fails the test instead of skipping it.
#include <string>

namespace birdseye::testing_util {

// The repository's ../shared/data/real folder (canonical path) when present, else "".
std::string RealDataDir();

// True when the environment variable BIRDSEYE_REQUIRE_REAL_DATA is set to anything but "" or "0".
bool RealDataRequired();

}  // namespace birdseye::testing_util

// Declares `var` as ../shared/data/real/SUB. When that folder is absent the test is skipped, or
// fails when RealDataRequired().
#define BE_REQUIRE_REAL_DATA(var, sub)                                                                  \
  const std::string var = [] {                                                                          \
    const std::string root = ::birdseye::testing_util::RealDataDir();                                   \
    return root.empty() || !std::filesystem::is_directory(root + "/" + sub) ? std::string()             \
                                                                             : root + "/" + sub;        \
  }();                                                                                                  \
  if (var.empty()) {                                                                                    \
    if (::birdseye::testing_util::RealDataRequired())                                                   \
      GTEST_FAIL() << "../shared/data/real/" sub " is absent and BIRDSEYE_REQUIRE_REAL_DATA is set";   \
    else                                                                                                \
      GTEST_SKIP() << "../shared/data/real/" sub " is absent";                                          \
  }
