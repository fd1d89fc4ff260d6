#pragma once
// Running the command-line tools from tests, as a user's shell would.
#include <string>

namespace birdseye::testing_util {

struct Outcome {
  int status = -1;     // exit status; 128 + signal when killed by one
  std::string output;  // stdout and stderr
};

// Runs command through /bin/sh with stderr joined to stdout.
Outcome Shell(const std::string& command);

}  // namespace birdseye::testing_util
