#pragma once
// Running the command-line tools from tests, as a user's shell would.
#include <initializer_list>
#include <string>

namespace birdseye::testing_util {

struct Outcome {
  int status = -1;     // exit status; 128 + signal when killed by one
  std::string output;  // stdout and stderr
};

// Runs command through /bin/sh with stderr joined to stdout.
Outcome Shell(const std::string& command);

// The path of a built program: $BIRDSEYE_BUILD_DIR (default "build": tests run from the source
// root) / sub / name, e.g. Bin("node", "birdseye-node").
std::string Bin(const std::string& sub, const std::string& name);
// The first existing Bin(sub, name) of subs; name itself (for PATH) when none exists.
std::string FindBin(const std::string& name, std::initializer_list<const char*> subs);
// A file's whole content; "" when it cannot be read.
std::string ReadFile(const std::string& path);

}  // namespace birdseye::testing_util
