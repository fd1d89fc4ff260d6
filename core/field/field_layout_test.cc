#include "core/field/field_layout.h"

#include <fstream>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::field {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

const char* kGood = R"(
units: m
tag_family: tag36h11
polygon: {width: 4.0, length: 3.0}
floor_tags:
  - {id: 0, size: 0.16, x: 0.20, y: 0.20}
  - {id: 1, size: 0.16, x: 1.20, y: 0.20, yaw: 1.5707963267948966}
landmarks:
  - {id: 5, size: 0.1, position: [2.0, 3.0, 0.5], rpy: [1.5707963267948966, 0, 0]}
robots:
  - {name: r1, tag: 100, size: 0.10, height: 0.12}
lanes:
  - {name: outer, width: 0.3, centre: [[0.5, 0.5], [3.5, 0.5], [3.5, 2.5]]}
regions:
  - {name: parking, outline: [[0, 0], [1, 0], [1, 1], [0, 1]]}
lines:
  - {name: finish, points: [[2, 0], [2, 1.5]]}
background: {image: floor.png, x: 0, y: 0, width: 4.0}
)";

TEST(FieldLayout, LoadsTheDocumentedExample) {
  const FieldLayout f = LoadFieldLayout(Write("good.yaml", kGood));
  ASSERT_EQ(f.floor_tags.size(), 2u);
  ASSERT_EQ(f.robots.size(), 1u);
  EXPECT_EQ(f.FindRobot(100)->name, "r1");
  EXPECT_EQ(f.FindRobot(0), nullptr);
  EXPECT_DOUBLE_EQ(f.width, 4.0);
  // Floor tag 0: lower-left corner first, counter-clockwise seen from above.
  const auto c0 = *f.KnownTagCorners(0);
  EXPECT_NEAR((c0[0] - Eigen::Vector3d(0.20, 0.20, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((c0[1] - Eigen::Vector3d(0.36, 0.20, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((c0[2] - Eigen::Vector3d(0.36, 0.36, 0)).norm(), 0, 1e-12);
  // Tag 1 turned 90 degrees about its lower-left corner: its x axis points along +y.
  const auto c1 = *f.KnownTagCorners(1);
  EXPECT_NEAR((c1[0] - Eigen::Vector3d(1.20, 0.20, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((c1[1] - Eigen::Vector3d(1.20, 0.36, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((c1[3] - Eigen::Vector3d(1.04, 0.20, 0)).norm(), 0, 1e-12);
  // Landmark standing upright (rolled 90 degrees about x): its top edge is higher.
  const auto l = *f.KnownTagCorners(5);
  EXPECT_NEAR(l[3].z() - l[0].z(), 0.1, 1e-12);
  EXPECT_FALSE(f.KnownTagCorners(100));
  ASSERT_EQ(f.lanes.size(), 1u);
  EXPECT_EQ(f.lanes[0].centre.size(), 3u);
  EXPECT_DOUBLE_EQ(f.lanes[0].width, 0.3);
  ASSERT_EQ(f.regions.size(), 1u);
  EXPECT_EQ(f.regions[0].outline.size(), 4u);
  ASSERT_EQ(f.lines.size(), 1u);
  EXPECT_EQ(f.lines[0].name, "finish");
  EXPECT_EQ(f.lines[0].b.y(), 1.5);
  EXPECT_EQ(f.background.image, testing::TempDir() + "floor.png");  // relative to the field file
}

TEST(FieldLayout, SaveLoadRoundTrip) {
  const FieldLayout f = LoadFieldLayout(Write("good2.yaml", kGood));
  const std::string path = testing::TempDir() + "saved.yaml";
  SaveFieldLayout(path, f);
  const FieldLayout g = LoadFieldLayout(path);
  ASSERT_EQ(g.floor_tags.size(), 2u);
  EXPECT_DOUBLE_EQ(g.floor_tags[1].yaw, f.floor_tags[1].yaw);
  for (int id : {0, 1, 5}) {
    const auto a = *f.KnownTagCorners(id), b = *g.KnownTagCorners(id);
    for (int k = 0; k < 4; ++k) EXPECT_LT((a[k] - b[k]).norm(), 1e-12);
  }
  EXPECT_EQ(g.robots[0].height, 0.12);
  ASSERT_EQ(g.lanes.size(), 1u);
  EXPECT_EQ(g.lanes[0].centre[2], f.lanes[0].centre[2]);
  EXPECT_EQ(g.regions[0].outline.size(), 4u);
  ASSERT_EQ(g.lines.size(), 1u);
  EXPECT_EQ(g.lines[0].a, f.lines[0].a);
  EXPECT_EQ(g.lines[0].b, f.lines[0].b);
  EXPECT_EQ(g.background.width, 4.0);
}

TEST(FieldLayout, UnsurveyedTagsLoadOnlyForTheSurvey) {
  const std::string text =
      "floor_tags:\n  - {id: 0, size: 0.12, x: 0.2, y: 0.3}\n  - {id: 4, size: 0.12, x: 1.0, y: 0.3}\n"
      "  - {id: 7, size: 0.12, surveyed: false}\n";
  const std::string path = Write("unsurveyed.yaml", text);
  try {
    LoadFieldLayout(path);
    FAIL() << "a layout with an unsurveyed tag loaded for tracking";
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": floor_tags[2] (id 7): surveyed: false"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("run birdseye-calib survey first"), std::string::npos) << e.what();
  }
  const FieldLayout f = LoadFieldLayout(path, Unsurveyed::kAllow);
  ASSERT_EQ(f.floor_tags.size(), 3u);
  EXPECT_TRUE(f.floor_tags[0].surveyed);
  EXPECT_FALSE(f.floor_tags[2].surveyed);
  EXPECT_TRUE(f.KnownTagCorners(4));
  EXPECT_FALSE(f.KnownTagCorners(7));  // no position to give
  // Written back as it was read; a survey's output (anchor, sigma) survives a round trip and
  // loads for tracking.
  FieldLayout g = f;
  SaveFieldLayout(testing::TempDir() + "unsurveyed_saved.yaml", g);
  const FieldLayout h = LoadFieldLayout(testing::TempDir() + "unsurveyed_saved.yaml", Unsurveyed::kAllow);
  ASSERT_EQ(h.floor_tags.size(), 3u);
  EXPECT_FALSE(h.floor_tags[2].surveyed);
  EXPECT_DOUBLE_EQ(h.floor_tags[1].x, 1.0);
  g.floor_tags[0].anchor = true;
  g.floor_tags[2] = {7, 0.12, 2.5, 1.25, 0.3, true, false, 0.42};
  SaveFieldLayout(testing::TempDir() + "surveyed_saved.yaml", g);
  const FieldLayout k = LoadFieldLayout(testing::TempDir() + "surveyed_saved.yaml");
  EXPECT_TRUE(k.floor_tags[0].anchor);
  EXPECT_FALSE(k.floor_tags[1].anchor);
  EXPECT_TRUE(k.floor_tags[2].surveyed);
  EXPECT_DOUBLE_EQ(k.floor_tags[2].sigma_mm, 0.42);
  EXPECT_DOUBLE_EQ(k.floor_tags[2].yaw, 0.3);
  EXPECT_DOUBLE_EQ(k.floor_tags[2].x, 2.5);
}

void ExpectError(const std::string& text, const std::string& needle) {
  const std::string path = Write("bad.yaml", text);
  try {
    LoadFieldLayout(path);
    FAIL() << "no error; expected " << needle;
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(FieldLayout, BadInputNamesTheField) {
  ExpectError("floor_tags:\n  - {id: 3, size: 0.1, x: 0, y: 0}\n  - {id: 3, size: 0.1, x: 1, y: 0}\n",
              "floor_tags[1].id: tag id 3 is listed twice (first at floor_tags[0])");
  ExpectError("floor_tags:\n  - {id: 3, size: 0.1, x: 0, y: 0}\nrobots:\n  - {name: a, tag: 3, size: 0.1, height: 0.1}\n",
              "robots[0].tag: tag id 3 is listed twice");
  ExpectError("floor_tags:\n  - {id: 3, size: -0.1, x: 0, y: 0}\n", "floor_tags[0].size: expected a finite number in (0, 2] m, got -0.1");
  ExpectError("floor_tags:\n  - {id: 3, size: 0.1, y: 0}\n", "floor_tags[0].x: missing required key");
  ExpectError("floor_tags:\n  - {id: 3, size: 0.1, x: 0, y: 0, sigma_mm: -1}\n", "floor_tags[0].sigma_mm: expected a finite number in [0, 1e+06] mm, got -1");
  ExpectError("floor_tags:\n  - {id: 3, size: 0.1, x: 0, y: 0, surveyed: maybe}\n", "floor_tags[0].surveyed: has the wrong type");
  ExpectError("robots:\n  - {name: a, tag: 4, size: 0.1, height: high}\n", "robots[0].height: has the wrong type");
  ExpectError("tag_family: tag16h5\n", "tag_family: only tag36h11");
  ExpectError("units: mm\n", "units:");
  ExpectError("landmarks:\n  - {id: 1, size: 0.1, position: [0, 0]}\n", "landmarks[0].position: expected 3 numbers");
  ExpectError("landmarks:\n  - {id: 1, size: 0.1, position: [0, 0, 1]}\n", "needs an orientation");
  ExpectError("floor_tags: {id: 1}\n", "floor_tags: expected a list");
  ExpectError("floor_tags: [\n", "malformed YAML");
  ExpectError("lanes:\n  - {name: a, width: 0.3, centre: [[0, 0]]}\n", "lanes[0].centre: needs at least 2 points");
  ExpectError("lanes:\n  - {name: a, width: 0, centre: [[0, 0], [1, 1]]}\n", "lanes[0].width: expected a finite number in (0, 1000] m, got 0");
  ExpectError("regions:\n  - {name: a, outline: [[0, 0], [1], [1, 1]]}\n", "regions[0].outline[1]: expected [x, y]");
  ExpectError("lines:\n  - {name: a, points: [[0, 0], [1, 1], [2, 2]]}\n", "lines[0].points: a line has exactly 2 points");
  ExpectError("lines:\n  - {name: a, points: [[1, 1], [1, 1]]}\n", "lines[0].points: the two points coincide");
}

// The issue's attacks on field files, each refused naming the field and its range.
TEST(FieldLayout, StrictNumbersIdsAndKeys) {
  ExpectError("robots:\n  - {name: a, tag: 4, size: 0.1, height: .nan}\n", "robots[0].height: expected a finite number in [0, 5] m, got nan");
  ExpectError("robots:\n  - {name: a, tag: 4, size: 0.1, height: .inf}\n", "robots[0].height: expected a finite number");
  ExpectError("robots:\n  - {name: a, tag: 4, size: 0.1, height: 1e300}\n", "robots[0].height: expected a finite number in [0, 5] m, got 1e+300");
  ExpectError("robots:\n  - {name: a, tag: 99999, size: 0.1, height: 0.1}\n", "robots[0].tag: expected an integer in 0..586, got 99999");
  ExpectError("robots:\n  - {name: a, tag: -1, size: 0.1, height: 0.1}\n", "robots[0].tag: expected an integer in 0..586, got -1");
  ExpectError("robots:\n  - {name: a, tag: 4, size: 0.1, height: 0.1, radius: -0.2}\n", "robots[0].radius: expected a finite number in [0, 10] m");
  ExpectError("robtos:\n  - {name: a, tag: 4, size: 0.1, height: 0.1}\n", "robtos: unknown key, did you mean robots?");
  ExpectError("robots:\n  - {name: a, tag: 4, size: 0.1, hieght: 0.1}\n", "robots[0].hieght: unknown key, did you mean height?");
  ExpectError("floor_tags:\n  - {id: 3, size: 0.1, x: .nan, y: 0}\n", "floor_tags[0].x: expected a finite number in [-1000, 1000] m");
  ExpectError("floor_tags:\n  - {id: 3, size: 0.1, x: 0, y: 0, yaw: 1e300}\n", "floor_tags[0].yaw: expected a finite number in [-10, 10] rad");
  ExpectError("landmarks:\n  - {id: 1, size: 0.1, position: [0, .inf, 1], rpy: [0, 0, 0]}\n", "landmarks[0].position[1]: expected a finite number");
  ExpectError("regions:\n  - {name: a, outline: [[0, 0], [1, .nan], [1, 1]]}\n", "regions[0].outline[1][1]: expected a finite number");
  ExpectError("robots:\n  - {name: \"\", tag: 4, size: 0.1, height: 0.1}\n", "robots[0].name: expected a name of 1..64 characters");
  ExpectError("robots:\n  - 7\n", "robots[0]: expected a map with keys name, tag, size, height, yaw_offset, radius");
}

}  // namespace
}  // namespace birdseye::field

namespace birdseye::field {
namespace {
TEST(FieldLayout, TheShippedExampleLoads) {
  // Tests run from the repository root.
  const FieldLayout f = LoadFieldLayout("deploy/examples/field.yaml");
  EXPECT_EQ(f.floor_tags.size(), 6u);
  EXPECT_EQ(f.landmarks.size(), 1u);
  EXPECT_EQ(f.robots.size(), 2u);
  EXPECT_EQ(f.FindRobot(101)->name, "r2");
}
}  // namespace
}  // namespace birdseye::field
