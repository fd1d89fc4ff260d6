#include "node/frame_times.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/util/config_error.h"
#include "node/source.h"

namespace birdseye::node {
namespace {

namespace fs = std::filesystem;

fs::path MakeDir(const std::string& name, const std::vector<std::string>& images) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& image : images) cv::imwrite((dir / image).string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(image[0])));
  return dir;
}

std::string Write(const fs::path& dir, const std::string& text) {
  const fs::path path = dir / kFrameTimesFile;
  std::ofstream(path) << text;
  return path.string();
}

// The message of the ConfigError that `f` throws ("" when it throws none).
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const util::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ReadFrameTimes, RowsWithAndWithoutHeaderAndExposure) {
  const fs::path dir = MakeDir("times_parse", {});
  auto times = ReadFrameTimes(Write(dir, "file,t,exposure\na.png,1.5,0.004\n# a comment\n\nb.png, 1.533333333 ,\nc.png,1781000000.25\n"));
  ASSERT_EQ(times.size(), 3u);
  EXPECT_EQ(times.at("a.png").t_capture_ns, 1'500'000'000);
  EXPECT_EQ(times.at("a.png").exposure_s, 0.004);
  EXPECT_EQ(times.at("a.png").line, 2);
  EXPECT_EQ(times.at("b.png").t_capture_ns, 1'533'333'333);
  EXPECT_EQ(times.at("b.png").exposure_s, 0);  // empty: not known
  EXPECT_EQ(times.at("c.png").t_capture_ns, 1'781'000'000'250'000'000);  // wall-clock seconds keep 0.25 s exactly
  times = ReadFrameTimes(Write(dir, "a.png,0\nb.png,0.1,0.01\n"));  // no header
  EXPECT_EQ(times.at("a.png").t_capture_ns, 0);
  EXPECT_EQ(times.at("b.png").exposure_s, 0.01);
}

TEST(ReadFrameTimes, ABadLineNamesTheFileTheLineAndTheField) {
  const fs::path dir = MakeDir("times_bad", {});
  const std::string path = (dir / kFrameTimesFile).string();
  auto error = [&](const std::string& text) { return ErrorOf([&] { ReadFrameTimes(Write(dir, text)); }); };
  EXPECT_EQ(error("file,t\na.png,0.1\nb.png,zero\n"), path + ": line 3 column t: expected a number, got 'zero'");
  EXPECT_EQ(error("a.png,0.1,0.004,9\n"), path + ": line 1: expected file,t[,exposure] (2 or 3 cells), got 4");
  EXPECT_EQ(error("a.png,1\nb.png\n"), path + ": line 2: expected file,t[,exposure] (2 or 3 cells), got 1");
  EXPECT_NE(error("a.png,-1\n").find(path + ": line 1 column t: expected a finite number in [0, 9e+09] s, got -1"), std::string::npos)
      << error("a.png,-1\n");
  EXPECT_NE(error("a.png,1,2\n").find(path + ": line 1 column exposure: expected a finite number in [0, 1] s, got 2"), std::string::npos)
      << error("a.png,1,2\n");
  EXPECT_EQ(error("a.png,1\nsub/b.png,2\n"), path + ": line 2 column file: expected an image's name in the folder (no '/'), got 'sub/b.png'");
  EXPECT_EQ(error("a.png,1\n,2\n"), path + ": line 2 column file: expected an image's name in the folder (no '/'), got ''");
  EXPECT_EQ(error("a.png,1\nb.png,2\na.png,3\n"), path + ": line 3 column file: 'a.png' is listed twice (first on line 1)");
  EXPECT_EQ(error("file,t,exposure\n"), path + ": no rows (expected file,t[,exposure] per image)");
}

TEST(ImagesSource, TimesCsvStampsEveryFrameWithItsTimeAndExposureInTimeOrder) {
  const fs::path dir = MakeDir("times_source", {"a.png", "b.png", "c.png"});
  Write(dir, "file,t,exposure\na.png,10.0,0.004\nb.png,9.5\nc.png,10.25,0.002\n");
  SourceOptions options;
  options.file_fps = 1;  // not used: the times come from times.csv
  auto source = OpenSource("images:" + dir.string(), options);
  EXPECT_EQ(source->Describe(), "images:" + dir.string() + " (3 files, times from times.csv)");
  std::vector<std::tuple<std::string, uint64_t, int64_t, double>> frames;
  for (SourceResult r = source->Next(); r.status != SourceResult::Status::kEnd; r = source->Next()) {
    ASSERT_EQ(r.status, SourceResult::Status::kFrame);
    frames.emplace_back(r.frame.source, r.frame.seq, r.frame.t_capture_ns, r.frame.exposure_s);
  }
  EXPECT_EQ(frames, (std::vector<std::tuple<std::string, uint64_t, int64_t, double>>{
                        {"b.png", 0, 9'500'000'000, 0}, {"a.png", 1, 10'000'000'000, 0.004}, {"c.png", 2, 10'250'000'000, 0.002}}));
}

TEST(ImagesSource, TimesCsvMustCoverExactlyTheFolder) {
  const fs::path dir = MakeDir("times_cover", {"a.png", "b.png", "c.png"});
  const std::string path = (dir / kFrameTimesFile).string();
  auto error = [&](const std::string& text) {
    Write(dir, text);
    return ErrorOf([&] { OpenSource("images:" + dir.string(), {}); });
  };
  EXPECT_EQ(error("a.png,1\nc.png,3\n"),
            path + ": no row for 1 image file(s) of the folder: b.png (every image needs file,t[,exposure])");
  EXPECT_EQ(error("a.png,1\nb.png,2\nc.png,3\nd.png,4\nz.png,5\n"), path + ": line 4 column file: 'd.png' is not an image file of the folder");
  EXPECT_EQ(error("a.png,1\nb.png,x\nc.png,3\n"), path + ": line 2 column t: expected a number, got 'x'");
  // Without times.csv the frames are stamped from --file-fps as before.
  fs::remove(path);
  auto source = OpenSource("images:" + dir.string(), {});
  source->Next();
  EXPECT_EQ(source->Next().frame.t_capture_ns, 33'333'333);
}

}  // namespace
}  // namespace birdseye::node
