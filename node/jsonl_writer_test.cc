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
  d.t_capture_ns = 245'833'333;  // 12.5 ms into the frame (its row's time)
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
  EXPECT_DOUBLE_EQ(d["t"].get<double>(), 0.245833333);  // s, the detection's own instant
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

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::vector<std::string> Files(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The "frame" fields of every line of path, in order.
std::vector<int> Frames(const std::string& path) {
  std::vector<int> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line)["frame"].get<int>());
  return out;
}

TEST(JsonlWriter, RotatedNamesNumberTheStem) {
  EXPECT_EQ(RotatedPath("out/zone1.jsonl", 0), "out/zone1.0000.jsonl");
  EXPECT_EQ(RotatedPath("out/zone1.jsonl", 12345), "out/zone1.12345.jsonl");
  EXPECT_EQ(RotatedPath("zone1.log", 7), "zone1.log.0007.jsonl");
}

TEST(JsonlWriter, RotatesBySizeKeepsTheNewestAndLeavesOtherFiles) {
  const std::string dir = FreshDir("jsonl_rotate");
  for (const char* f : {"z.jsonl", "z.1.jsonl", "z.0001.jsonl.bak", "zz.0000.jsonl", "z.00x1.jsonl", "notes.txt"}) {
    std::ofstream(dir + "/" + f) << "keep me\n";
  }
  const std::string line = FrameToJson(Result(), 100).dump() + "\n";
  JsonlWriterOptions o;
  o.path = dir + "/z.jsonl";
  o.max_bytes = 3 * line.size() + 1;  // three lines a file (frames below 1000 print as wide as 100)
  o.keep = 3;
  {
    JsonlWriter w(o);
    for (int i = 100; i < 130; ++i) w.Write(FrameToJson(Result(), i));  // 30 lines: files 0..9
    EXPECT_EQ(w.current_path(), dir + "/z.0009.jsonl");
    EXPECT_EQ(w.dropped_lines(), 0u);
  }
  EXPECT_EQ(Files(dir), (std::vector<std::string>{"notes.txt", "z.0001.jsonl.bak", "z.0007.jsonl", "z.0008.jsonl", "z.0009.jsonl",
                                                  "z.00x1.jsonl", "z.1.jsonl", "z.jsonl", "zz.0000.jsonl"}));
  EXPECT_EQ(Frames(dir + "/z.0007.jsonl"), (std::vector<int>{121, 122, 123}));
  EXPECT_EQ(Frames(dir + "/z.0009.jsonl"), (std::vector<int>{127, 128, 129}));
  for (const auto& f : Files(dir)) {
    if (f.rfind("z.000", 0) == 0 && f.size() == 12) continue;
    std::ifstream in(dir + "/" + f);
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "keep me") << f;
  }
  // A restart continues the numbering: nothing of the first run is overwritten.
  JsonlWriter again(o);
  again.Write(FrameToJson(Result(), 200));
  EXPECT_EQ(again.current_path(), dir + "/z.0010.jsonl");
  EXPECT_EQ(Frames(dir + "/z.0009.jsonl"), (std::vector<int>{127, 128, 129}));
  EXPECT_FALSE(fs::exists(dir + "/z.0007.jsonl"));  // keep 3: 8, 9 and the new 10
}

TEST(JsonlWriter, EveryFileStaysWithinMaxBytesAndNoLineIsLost) {
  const std::string dir = FreshDir("jsonl_sizes");
  JsonlWriterOptions o;
  o.path = dir + "/out.jsonl";
  o.max_bytes = 2000;
  {
    JsonlWriter w(o);
    for (int i = 0; i < 200; ++i) w.Write(FrameToJson(Result(), i));
  }
  std::vector<int> frames;
  const auto files = Files(dir);
  ASSERT_GT(files.size(), 5u);
  for (const auto& f : files) {
    EXPECT_LE(fs::file_size(dir + "/" + f), 2000u) << f;
    const auto more = Frames(dir + "/" + f);
    frames.insert(frames.end(), more.begin(), more.end());
  }
  ASSERT_EQ(frames.size(), 200u);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(frames[i], i);
}

TEST(JsonlWriterOptions, StandardOutputNeverRotates) {
  std::string why;
  EXPECT_TRUE((JsonlWriterOptions{"-", 0, 0}.Check(&why))) << why;
  EXPECT_FALSE((JsonlWriterOptions{"-", 1000, 0}.Check(&why)));
  EXPECT_EQ(why, "--output-max-bytes: standard output (jsonl:-) is never rotated; give jsonl:FILE");
  EXPECT_FALSE((JsonlWriterOptions{"f.jsonl", 0, 3}.Check(&why)));
  EXPECT_EQ(why, "--output-keep: needs --output-max-bytes (files are rotated by size)");
  EXPECT_FALSE((JsonlWriterOptions{"f.jsonl", 1000, -1}.Check(&why)));
  EXPECT_EQ(why, "--output-keep: expected >= 0 files (0: keep all), got -1");
}

}  // namespace
}  // namespace birdseye::node
