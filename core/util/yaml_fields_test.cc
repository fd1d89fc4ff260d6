#include "core/util/yaml_fields.h"

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

namespace birdseye::util {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(LoadYamlFile, MissingFileNamesIt) {
  try {
    LoadYamlFile("/nonexistent/field.yaml");
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/field.yaml");
    EXPECT_NE(std::string(e.what()).find("file not found"), std::string::npos);
  }
}

TEST(LoadYamlFile, MalformedYamlGivesLine) {
  const auto path = WriteTemp("bad.yaml", "a: 1\nb: [1, 2\nc: 3\n");
  try {
    LoadYamlFile(path);
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("malformed YAML at line"), std::string::npos) << e.what();
  }
}

TEST(Require, NamesFieldPathOnWrongType) {
  const YAML::Node node = YAML::Load("{height: tall}");
  try {
    Require<double>(node, "height", "f.yaml", "robots[2]");
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "robots[2].height");
    EXPECT_EQ(std::string(e.what()).rfind("f.yaml: robots[2].height:", 0), 0u) << e.what();
  }
  EXPECT_DOUBLE_EQ(Optional<double>(node, "size", 0.5, "f.yaml", ""), 0.5);
}

}  // namespace
}  // namespace birdseye::util
