#include "node/source.h"

#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/util/config_error.h"
#include "node/latest_frame.h"

namespace birdseye::node {
namespace {

namespace fs = std::filesystem;

fs::path MakeDir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ImagesSource, EveryImageInSortedNameOrderWithTimestamps) {
  const fs::path dir = MakeDir("images_sorted");
  for (const char* name : {"b.png", "a.png", "c.jpg"}) {
    cv::imwrite((dir / name).string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(name[0], 0, 0)));
  }
  std::ofstream(dir / "notes.txt") << "not an image";
  SourceOptions options;
  options.file_fps = 10;
  auto source = OpenSource("images:" + dir.string(), options);
  EXPECT_FALSE(source->live());
  std::vector<std::string> names;
  for (SourceResult r = source->Next(); r.status != SourceResult::Status::kEnd; r = source->Next()) {
    ASSERT_EQ(r.status, SourceResult::Status::kFrame);
    EXPECT_EQ(r.frame.gray.type(), CV_8UC1);
    EXPECT_EQ(r.frame.seq, names.size());
    EXPECT_EQ(r.frame.t_capture_ns, static_cast<int64_t>(names.size()) * 100'000'000);
    names.push_back(r.frame.source);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"a.png", "b.png", "c.jpg"}));
}

TEST(ImagesSource, UnreadableImageIsReportedByNameAndSkipped) {
  const fs::path dir = MakeDir("images_bad");
  cv::imwrite((dir / "a.png").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(1)));
  std::ofstream(dir / "b.png") << "garbage, not a png";
  cv::imwrite((dir / "c.png").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(3)));
  auto source = OpenSource("images:" + dir.string(), {});
  EXPECT_EQ(source->Next().status, SourceResult::Status::kFrame);
  const SourceResult bad = source->Next();
  EXPECT_EQ(bad.status, SourceResult::Status::kBadFrame);
  EXPECT_NE(bad.error.find("b.png"), std::string::npos);
  const SourceResult c = source->Next();
  EXPECT_EQ(c.status, SourceResult::Status::kFrame);
  EXPECT_EQ(c.frame.source, "c.png");
  EXPECT_EQ(source->Next().status, SourceResult::Status::kEnd);
}

TEST(OpenSource, BadSpecsNameTheSource) {
  auto expect = [](const std::string& spec, const std::string& needle) {
    try {
      OpenSource(spec, {});
      ADD_FAILURE() << "no error for " << spec;
    } catch (const util::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect("nowhere", "source needs a kind");
  expect("ftp:x", "unknown source kind 'ftp'");
  expect("images:/nonexistent/dir", "/nonexistent/dir: images: folder not found");
  expect("images:" + MakeDir("images_empty").string(), "no image files");
  expect("video:/nonexistent.mp4", "video: file not found");
  expect("sim:/nonexistent/scene.yaml", "/nonexistent/scene.yaml: file not found");
}

TEST(LatestFrameSlot, KeepsOnlyTheNewestAndCountsDrops) {
  LatestFrameSlot slot;
  for (uint64_t i = 0; i < 5; ++i) {
    pipeline::Frame f;
    f.seq = i;
    slot.Put(f);
  }
  auto f = slot.Take(std::chrono::milliseconds(10));
  ASSERT_TRUE(f);
  EXPECT_EQ(f->seq, 4u);
  EXPECT_EQ(slot.dropped(), 4u);
  EXPECT_FALSE(slot.Take(std::chrono::milliseconds(1)));
  // A consumer waiting on another thread wakes with the next frame.
  std::thread producer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    pipeline::Frame g;
    g.seq = 9;
    slot.Put(g);
  });
  auto g = slot.Take(std::chrono::seconds(5));
  producer.join();
  ASSERT_TRUE(g);
  EXPECT_EQ(g->seq, 9u);
  slot.Close();
  EXPECT_FALSE(slot.Take(std::chrono::seconds(5)));
}

}  // namespace
}  // namespace birdseye::node

#include <opencv2/videoio.hpp>

#include "sim/scene.h"

namespace birdseye::node {
namespace {

TEST(SimSource, RendersTheSceneFileFramesWithSimTimestamps) {
  const fs::path dir = MakeDir("sim_source");
  sim::ZoneSceneOptions o;
  o.width = 320;
  o.height = 180;
  o.fps = 20;
  o.render.supersample = 1;
  sim::SaveSceneOptions((dir / "scene.yaml").string(), o);
  auto source = OpenSource("sim:" + (dir / "scene.yaml").string() + "?frames=3", {});
  int n = 0;
  for (SourceResult r = source->Next(); r.status != SourceResult::Status::kEnd; r = source->Next(), ++n) {
    ASSERT_EQ(r.status, SourceResult::Status::kFrame);
    EXPECT_EQ(r.frame.gray.cols, 320);
    EXPECT_EQ(r.frame.t_capture_ns, n * 50'000'000);
  }
  EXPECT_EQ(n, 3);
  EXPECT_THROW(OpenSource("sim:" + (dir / "scene.yaml").string() + "?frames=abc", {}), util::ConfigError);
}

TEST(VideoSource, EveryFrameOfAFileInOrder) {
  const fs::path path = MakeDir("video_source") / "clip.avi";
  cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, cv::Size(64, 48), true);
  if (!writer.isOpened()) GTEST_SKIP() << "this OpenCV cannot write MJPG/AVI";
  for (int i = 0; i < 5; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i * 50, i * 50, i * 50)));
  writer.release();
  auto source = OpenSource("video:" + path.string(), {});
  int n = 0;
  for (SourceResult r = source->Next(); r.status != SourceResult::Status::kEnd; r = source->Next(), ++n) {
    ASSERT_EQ(r.frame.gray.type(), CV_8UC1);
    EXPECT_EQ(r.frame.seq, static_cast<uint64_t>(n));
    EXPECT_EQ(r.frame.t_capture_ns, n * 40'000'000);
    EXPECT_NEAR(cv::mean(r.frame.gray)[0], n * 50, 6);
  }
  EXPECT_EQ(n, 5);
}

}  // namespace
}  // namespace birdseye::node
