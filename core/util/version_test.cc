#include "core/util/version.h"

#include <regex>

#include <gtest/gtest.h>

namespace {

using birdseye::util::GitDescribe;
using birdseye::util::ProjectVersion;
using birdseye::util::VersionLine;

TEST(Version, ProjectVersionIsSemantic) {
  EXPECT_TRUE(std::regex_match(ProjectVersion(), std::regex(R"(\d+\.\d+\.\d+)"))) << ProjectVersion();
}

TEST(Version, LineNamesProgramVersionAndGit) {
  const std::string line = VersionLine("birdseye-node");
  if (GitDescribe().empty()) {
    EXPECT_EQ(line, "birdseye-node " + ProjectVersion());
  } else {
    EXPECT_EQ(line, "birdseye-node " + ProjectVersion() + " (git " + GitDescribe() + ")");
    // git describe --always: a tag-based name or an abbreviated hash, maybe "-dirty".
    EXPECT_TRUE(std::regex_match(GitDescribe(), std::regex(R"([0-9A-Za-z._/-]*[0-9a-f]{7,}(-dirty)?)"))) << GitDescribe();
  }
}

}  // namespace
