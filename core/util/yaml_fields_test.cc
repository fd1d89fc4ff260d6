#include "core/util/yaml_fields.h"

#include <cstdio>
#include <fstream>
#include <functional>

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

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(CheckKeys, UnknownKeyNamesTheNearestKnownOne) {
  const YAML::Node root = YAML::Load("{units: m, robtos: []}");
  EXPECT_EQ(ErrorOf([&] { CheckKeys(root, {"units", "floor_tags", "robots"}, "field.yaml", ""); }),
            "field.yaml: robtos: unknown key, did you mean robots?");
  const YAML::Node robot = YAML::Load("{name: r1, hieght: 0.1}");
  EXPECT_EQ(ErrorOf([&] { CheckKeys(robot, {"name", "tag", "height"}, "f.yaml", "robots[2]"); }),
            "f.yaml: robots[2].hieght: unknown key, did you mean height?");
  // Nothing near: the known keys are listed.
  EXPECT_EQ(ErrorOf([&] { CheckKeys(robot, {"name", "tag"}, "f.yaml", "robots[0]"); }),
            "f.yaml: robots[0].hieght: unknown key; expected one of name, tag");
  EXPECT_EQ(ErrorOf([&] { CheckKeys(YAML::Load("{name: a, name: b}"), {"name"}, "f.yaml", "lanes[1]"); }),
            "f.yaml: lanes[1].name: key given twice");
  EXPECT_NE(ErrorOf([&] { CheckKeys(YAML::Load("[1, 2]"), {"name"}, "f.yaml", "lanes[1]"); }).find("lanes[1]: expected a map with keys name"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([&] { CheckKeys(robot, {"name", "height", "hieght"}, "f.yaml", ""); }), "");
}

TEST(NearestName, SwapsAndCaseCountAsOneEdit) {
  EXPECT_EQ(NearestName("robtos", {"robots", "lanes"}), "robots");
  EXPECT_EQ(NearestName("Robots", {"robots", "lanes"}), "robots");
  EXPECT_EQ(NearestName("xyz", {"robots", "lanes"}), "");
  EXPECT_EQ(NearestName("fx", {"x", "y"}), "x");
}

TEST(RequireNumber, RefusesNanInfHugeAndOutOfRange) {
  const YAML::Node n = YAML::Load("{a: .nan, b: .inf, c: 1e300, d: -0.5, e: 0.25, f: 1e999}");
  const Range unit = Within(0, 1, "m");
  EXPECT_EQ(ErrorOf([&] { RequireNumber(n, "a", unit, "f.yaml", "robots[2]"); }),
            "f.yaml: robots[2].a: expected a finite number in [0, 1] m, got nan");
  EXPECT_NE(ErrorOf([&] { RequireNumber(n, "b", Range(), "f.yaml", ""); }).find("b: expected a finite number in any finite value, got inf"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { RequireNumber(n, "c", unit, "f.yaml", ""); }).find("got 1e+300"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { RequireNumber(n, "d", Positive(2, "m"), "f.yaml", ""); }).find("d: expected a finite number in (0, 2] m, got -0.5"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { RequireNumber(n, "f", unit, "f.yaml", ""); }).find("f: has the wrong type"), std::string::npos);
  EXPECT_DOUBLE_EQ(RequireNumber(n, "e", unit, "f.yaml", ""), 0.25);
  EXPECT_DOUBLE_EQ(OptionalNumber(n, "g", 0.5, unit, "f.yaml", ""), 0.5);
  EXPECT_NE(ErrorOf([&] { RequireNumbers(YAML::Load("{v: [1, .nan]}"), "v", 2, unit, "f.yaml", "camera"); })
                .find("camera.v[1]: expected a finite number"),
            std::string::npos);
}

TEST(RequireInteger, RangeWrongTypeAndOverflow) {
  const YAML::Node n = YAML::Load("{tag: 99999, neg: -1, big: 99999999999, huge: 999999999999999999999, frac: 1.5, ok: 586}");
  EXPECT_EQ(ErrorOf([&] { RequireInteger(n, "tag", 0, 586, "f.yaml", "robots[0]"); }),
            "f.yaml: robots[0].tag: expected an integer in 0..586, got 99999");
  EXPECT_NE(ErrorOf([&] { RequireInteger(n, "neg", 0, 586, "f.yaml", ""); }).find("got -1"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { RequireInteger(n, "big", 0, 586, "f.yaml", ""); }).find("got 99999999999"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { RequireInteger(n, "huge", 0, 586, "f.yaml", ""); }).find("expected an integer in 0..586"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { RequireInteger(n, "frac", 0, 586, "f.yaml", ""); }).find("expected an integer"), std::string::npos);
  EXPECT_EQ(RequireInteger(n, "ok", 0, 586, "f.yaml", ""), 586);
}

TEST(RequireName, LengthAndControlCharacters) {
  const YAML::Node n = YAML::Load("{a: \"\", b: \"x\\ty\", c: r1}");
  EXPECT_NE(ErrorOf([&] { RequireName(n, "a", 64, "f.yaml", ""); }).find("a: expected a name of 1..64 characters"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { RequireName(n, "b", 64, "f.yaml", ""); }).find("control characters"), std::string::npos);
  EXPECT_EQ(RequireName(n, "c", 64, "f.yaml", ""), "r1");
}

TEST(LoadYamlFile, DeepNestingIsAnErrorNotACrash) {
  const auto path = WriteTemp("deep.yaml", std::string(100000, '[') + std::string(100000, ']'));
  EXPECT_NE(ErrorOf([&] { LoadYamlFile(path); }).find(path + ": "), std::string::npos);
}

}  // namespace
}  // namespace birdseye::util
