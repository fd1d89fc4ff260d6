#pragma once
// The version every binary reports (--version, NodeStatus.version, WorldState.aggregator_version,
// the MCAP header's library): the project version and `git describe --always --dirty` baked in at
// build time (core/util/version.cmake). Only version.cc sees the generated header, so a new
// commit recompiles one file and relinks.
#include <string>

namespace birdseye::util {

// The project version from CMake's project(), e.g. "0.1.0".
std::string ProjectVersion();

// `git describe --always --dirty` of the source tree at build time, e.g. "8242bbf" or
// "8242bbf-dirty"; "" when it was not built from a git checkout.
std::string GitDescribe();

// "PROGRAM 0.1.0 (git 8242bbf)", or "PROGRAM 0.1.0" without git; what --version prints.
std::string VersionLine(const std::string& program);

}  // namespace birdseye::util
