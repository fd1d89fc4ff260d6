#include "node/jsonl_writer.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::node {
namespace {

namespace fs = std::filesystem;

pipeline::ZoneFrameResult Result() {
  pipeline::ZoneFrameResult r;
  r.seq = 7;
  r.t_capture_ns = 233'333'333;
  r.source = "b.png";
  r.known_tags = {1, 4};
  r.unknown_tags = {300};
  r.detect_ms = 8.5;
  r.map_ms = 0.25;
  pipeline::RobotDetection d;
  d.tag = 12;
  d.robot = "r1";
  d.pose.x = 0.5;
  d.pose.y = 1.5;
  d.pose.yaw = -1.0;
  d.pose.cov_xy << 1e-6, 2e-7, 3e-7, 4e-6;
  d.pose.yaw_var = 1e-3;
  d.pose.height = 0.08;
  d.detection.decision_margin = 50;
  d.detection.hamming = 0;
  d.corners.pixels = {Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4), Eigen::Vector2d(5, 6), Eigen::Vector2d(7, 8)};
  d.corners.refined = false;
  r.robots = {d};
  return r;
}

TEST(FrameToJson, TheDocumentedFieldsWithTheirValues) {
  const auto j = FrameToJson(Result(), 3);
  EXPECT_EQ(j["frame"], 3);
  EXPECT_EQ(j["seq"], 7);
  EXPECT_EQ(j["source"], "b.png");
  EXPECT_EQ(j["t_capture_ns"], 233'333'333);
  EXPECT_EQ(j["detect_ms"], 8.5);
  EXPECT_EQ(j["map_ms"], 0.25);
  EXPECT_EQ(j["known_tags"], nlohmann::json({1, 4}));
  EXPECT_EQ(j["unknown_tags"], nlohmann::json({300}));
  ASSERT_EQ(j["detections"].size(), 1u);
  const auto& d = j["detections"][0];
  EXPECT_EQ(d["tag"], 12);
  EXPECT_EQ(d["robot"], "r1");
  EXPECT_EQ(d["x"], 0.5);
  EXPECT_EQ(d["y"], 1.5);
  EXPECT_EQ(d["yaw"], -1.0);
  // Row-major: xx, xy, yx, yy.
  EXPECT_EQ(d["cov"], nlohmann::json({1e-6, 2e-7, 3e-7, 4e-6}));
  EXPECT_EQ(d["yaw_var"], 1e-3);
  EXPECT_EQ(d["height"], 0.08);
  EXPECT_EQ(d["corners_px"], nlohmann::json({{1, 2}, {3, 4}, {5, 6}, {7, 8}}));
  EXPECT_EQ(d["decision_margin"], 50);
  EXPECT_EQ(d["hamming"], 0);
  EXPECT_EQ(d["refined"], false);
}

TEST(JsonlWriter, OneLinePerWriteOnDiskAtOnce) {
  const fs::path path = fs::path(testing::TempDir()) / "writer.jsonl";
  JsonlWriter writer(path.string());
  writer.Write(FrameToJson(Result(), 0));
  // Flushed line by line: readable while the writer is still open.
  {
    std::ifstream in(path);
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(nlohmann::json::parse(line)["frame"], 0);
    EXPECT_FALSE(std::getline(in, line));
  }
  writer.Write(FrameToJson(Result(), 1));
  std::ifstream in(path);
  std::string a, b;
  ASSERT_TRUE(std::getline(in, a) && std::getline(in, b));
  EXPECT_EQ(nlohmann::json::parse(b)["frame"], 1);
}

TEST(JsonlWriter, AnUnwritablePathIsNamed) {
  try {
    JsonlWriter writer("/nonexistent/folder/out.jsonl");
    ADD_FAILURE() << "no error";
  } catch (const util::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/folder/out.jsonl: cannot open the output file for writing");
  }
}

}  // namespace
}  // namespace birdseye::node
