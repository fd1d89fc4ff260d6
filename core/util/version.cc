#include "core/util/version.h"

#include "birdseye_version.h"  // generated into the build tree by core/util/version.cmake

namespace birdseye::util {

std::string ProjectVersion() { return BIRDSEYE_PROJECT_VERSION; }

std::string GitDescribe() { return BIRDSEYE_GIT_DESCRIBE; }

std::string VersionLine(const std::string& program) {
  const std::string git = GitDescribe();
  return program + " " + ProjectVersion() + (git.empty() ? "" : " (git " + git + ")");
}

}  // namespace birdseye::util
