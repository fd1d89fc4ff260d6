#include "node/gst_source.h"

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/util/clock.h"
#include "core/util/config_error.h"

namespace birdseye::node {
namespace {

namespace fs = std::filesystem;

// Frame i of a known pattern: i + 1 white squares on a dark gradient, odd size so that GStreamer
// pads the rows (GRAY8 strides are multiples of 4).
cv::Mat Pattern(int i, int width = 61, int height = 37) {
  cv::Mat m(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) m.at<uint8_t>(y, x) = static_cast<uint8_t>((x + 2 * y) % 100);
  }
  for (int k = 0; k <= i; ++k) cv::rectangle(m, cv::Rect(2 + (k % 8) * 7, 2 + (k / 8) * 7, 5, 5), cv::Scalar(255), cv::FILLED);
  return m;
}

// Writes frames 0..n-1 as DIR/f_%04d.png; returns them.
std::vector<cv::Mat> WriteFrames(const fs::path& dir, int n) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < n; ++i) {
    frames.push_back(Pattern(i));
    char name[32];
    std::snprintf(name, sizeof(name), "f_%04d.png", i);
    cv::imwrite((dir / name).string(), frames.back());
  }
  return frames;
}

std::string FilesPipeline(const fs::path& dir, const std::string& sink) {
  return "multifilesrc location=" + (dir / "f_%04d.png").string() +
         " index=0 caps=\"image/png,framerate=10/1\" ! pngdec ! videoconvert ! video/x-raw,format=GRAY8 ! " + sink;
}

bool Same(const cv::Mat& a, const cv::Mat& b) { return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0; }

TEST(PipelineWithAppsink, AppendsTheSinkNamesAnUnnamedOneAndKeepsANamedOne) {
  EXPECT_EQ(PipelineWithAppsink("videotestsrc"), "videotestsrc ! videoconvert ! video/x-raw,format=GRAY8 ! appsink name=birdseye");
  EXPECT_EQ(PipelineWithAppsink("v4l2src ! jpegdec ! appsink sync=false"), "v4l2src ! jpegdec ! appsink name=birdseye sync=false");
  EXPECT_EQ(PipelineWithAppsink("v4l2src ! appsink"), "v4l2src ! appsink name=birdseye");
  EXPECT_EQ(PipelineWithAppsink("libcamerasrc ! appsink name=birdseye drop=true"), "libcamerasrc ! appsink name=birdseye drop=true");
  EXPECT_EQ(PipelineWithAppsink("libcamerasrc ! appsink name=\"birdseye\""), "libcamerasrc ! appsink name=\"birdseye\"");
  // An appsink that is not last, or a name that only starts alike, is not ours.
  EXPECT_EQ(PipelineWithAppsink("v4l2src name=birdseye2"), "v4l2src name=birdseye2 ! videoconvert ! video/x-raw,format=GRAY8 ! appsink name=birdseye");
}

TEST(GrayFromPlane, EveryFormatGivesTheGreyOfItsPixelsHonouringStride) {
  std::mt19937 rng(7);
  const int w = 5, h = 3;
  cv::Mat bgr(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(rng() % 256, rng() % 256, rng() % 256);
  }
  cv::Mat truth;
  cv::cvtColor(bgr, truth, cv::COLOR_BGR2GRAY);
  // Builds rows of `bytes` per pixel (from `pixel`) padded to `stride` with 0xEE.
  auto plane = [&](int bytes, size_t stride, auto pixel) {
    std::vector<uint8_t> data(stride * h, 0xEE);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::vector<uint8_t> p = pixel(bgr.at<cv::Vec3b>(y, x), truth.at<uint8_t>(y, x), x);
        for (int k = 0; k < bytes; ++k) data[y * stride + x * bytes + k] = p[k];
      }
    }
    return data;
  };
  using V = cv::Vec3b;
  struct Case {
    std::string format;
    int bytes;
    std::function<std::vector<uint8_t>(V, uint8_t, int)> pixel;
  };
  const std::vector<Case> cases = {
      {"GRAY8", 1, [](V, uint8_t g, int) { return std::vector<uint8_t>{g}; }},
      {"NV12", 1, [](V, uint8_t g, int) { return std::vector<uint8_t>{g}; }},
      {"I420", 1, [](V, uint8_t g, int) { return std::vector<uint8_t>{g}; }},
      {"YUY2", 2, [](V, uint8_t g, int x) { return std::vector<uint8_t>{g, static_cast<uint8_t>(x % 2 ? 200 : 10)}; }},
      {"UYVY", 2, [](V, uint8_t g, int x) { return std::vector<uint8_t>{static_cast<uint8_t>(x % 2 ? 200 : 10), g}; }},
      {"BGR", 3, [](V c, uint8_t, int) { return std::vector<uint8_t>{c[0], c[1], c[2]}; }},
      {"RGB", 3, [](V c, uint8_t, int) { return std::vector<uint8_t>{c[2], c[1], c[0]}; }},
      {"BGRx", 4, [](V c, uint8_t, int) { return std::vector<uint8_t>{c[0], c[1], c[2], 0x55}; }},
      {"RGBA", 4, [](V c, uint8_t, int) { return std::vector<uint8_t>{c[2], c[1], c[0], 0x55}; }},
      {"xRGB", 4, [](V c, uint8_t, int) { return std::vector<uint8_t>{0x55, c[2], c[1], c[0]}; }},
      {"ABGR", 4, [](V c, uint8_t, int) { return std::vector<uint8_t>{0x55, c[0], c[1], c[2]}; }},
  };
  for (const auto& c : cases) {
    const size_t stride = static_cast<size_t>(w * c.bytes + 3);
    const auto data = plane(c.bytes, stride, c.pixel);
    const auto gray = GrayFromPlane(c.format, w, h, data.data(), stride);
    ASSERT_TRUE(gray) << c.format;
    EXPECT_TRUE(Same(*gray, truth)) << c.format << "\n" << *gray << "\n" << truth;
  }
  const std::vector<uint8_t> data(64, 0);
  EXPECT_FALSE(GrayFromPlane("RGB16", 2, 2, data.data(), 8));
  EXPECT_FALSE(GrayFromPlane("GRAY8", 0, 2, data.data(), 8));
}

TEST(GstSource, EveryFrameOfAFilePipelineWithItsPixelsAndBufferTimestamps) {
  const fs::path dir = fs::path(testing::TempDir()) / "gst_every";
  const auto frames = WriteFrames(dir, 8);
  GstSourceOptions o;
  o.pipeline = FilesPipeline(dir, "appsink name=birdseye sync=false");
  o.drop = false;  // the pipeline waits for the reader: every frame arrives
  const int64_t before_ns = util::WallNs();
  GstSource source(o);
  EXPECT_TRUE(source.live());
  std::vector<int64_t> stamps, read_at;
  for (SourceResult r = source.Next(); r.status != SourceResult::Status::kEnd; r = source.Next()) {
    if (r.status == SourceResult::Status::kIdle) continue;
    ASSERT_EQ(r.status, SourceResult::Status::kFrame) << r.error;
    ASSERT_LT(stamps.size(), frames.size());
    EXPECT_TRUE(Same(r.frame.gray, frames[stamps.size()])) << "frame " << stamps.size();
    EXPECT_EQ(r.frame.seq, stamps.size());
    stamps.push_back(r.frame.t_capture_ns);
    read_at.push_back(util::WallNs());
    std::this_thread::sleep_for(std::chrono::milliseconds(30));  // a slow reader
  }
  ASSERT_EQ(stamps.size(), frames.size());
  // The buffers' times, exactly 100 ms apart, on the wall clock of the start.
  for (size_t i = 0; i < stamps.size(); ++i) EXPECT_EQ(stamps[i] - stamps[0], static_cast<int64_t>(i) * 100'000'000) << i;
  EXPECT_GE(stamps[0], before_ns - 1'000'000'000);
  EXPECT_LE(stamps[0], read_at[0]);
  // ... not the read times, which follow the reader (~30 ms apart, not 100 ms).
  EXPECT_LT(read_at.back() - read_at.front(), 7 * 100'000'000 - 200'000'000);
  EXPECT_EQ(source.dropped(), 0u);
  EXPECT_EQ(source.Next().status, SourceResult::Status::kEnd);
}

TEST(GstSource, ASlowReaderGetsTheNewestFramesStampedByTheirBuffersAndCountsTheRest) {
  const fs::path dir = fs::path(testing::TempDir()) / "gst_latest";
  const int n = 20;
  const auto frames = WriteFrames(dir, n);
  GstSourceOptions o;
  o.pipeline = FilesPipeline(dir, "appsink name=birdseye");  // sync: 10 frames a second on the clock
  GstSource source(o);
  std::vector<std::pair<int, int64_t>> delivered;  // file index, capture time
  for (SourceResult r = source.Next(); r.status != SourceResult::Status::kEnd; r = source.Next()) {
    if (r.status == SourceResult::Status::kIdle) continue;
    ASSERT_EQ(r.status, SourceResult::Status::kFrame) << r.error;
    int index = -1;
    for (int i = 0; i < n; ++i) {
      if (Same(r.frame.gray, frames[i])) index = i;
    }
    ASSERT_GE(index, 0) << "a frame equal to none of the files";
    delivered.emplace_back(index, r.frame.t_capture_ns);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ASSERT_GE(delivered.size(), 3u);
  ASSERT_LT(delivered.size(), static_cast<size_t>(n));
  for (size_t k = 1; k < delivered.size(); ++k) {
    EXPECT_GT(delivered[k].first, delivered[k - 1].first);
    EXPECT_EQ(delivered[k].second - delivered[0].second, (delivered[k].first - delivered[0].first) * int64_t{100'000'000}) << k;
  }
  // Every frame up to the last delivered one was either delivered or counted as dropped.
  EXPECT_EQ(delivered.size() + source.dropped(), static_cast<size_t>(delivered.back().first - delivered.front().first + 1));
}

TEST(GstSource, BadPipelinesAreConfigErrorsNamingTheSource) {
  auto error = [](const std::string& spec) {
    try {
      OpenSource(spec, {});
    } catch (const util::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("gst:videotestsrc ! ! appsink").rfind("gst:videotestsrc ! ! appsink: cannot parse the pipeline: ", 0), 0u)
      << error("gst:videotestsrc ! ! appsink");
  EXPECT_NE(error("gst:no-such-element ! appsink").find("gst:no-such-element ! appsink: cannot parse the pipeline: no element"), std::string::npos);
  EXPECT_EQ(error("gst:videotestsrc name=birdseye ! fakesink"), "gst:videotestsrc name=birdseye ! fakesink: the element named birdseye must be an appsink");
  EXPECT_NE(error("gst:filesrc location=/nonexistent/x.png ! pngdec ! appsink").find("cannot start the pipeline"), std::string::npos)
      << error("gst:filesrc location=/nonexistent/x.png ! pngdec ! appsink");
  EXPECT_EQ(error("gst:videotestsrc?drop=2"), "gst:videotestsrc: drop: expected 0 (every frame) or 1 (the newest only), got '2'");
  EXPECT_NE(error("gst:videotestsrc?dorp=1").find("dorp: unknown parameter of gst: sources"), std::string::npos);
}

TEST(GstSource, AnErrorWhileRunningEndsTheSourceWithItsTextAndNoCrash) {
  // A PNG whose image data is corrupt: the pipeline starts, then decoding fails in its thread.
  const fs::path dir = fs::path(testing::TempDir()) / "gst_corrupt";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<uint8_t> png;
  cv::imencode(".png", Pattern(3), png);
  const std::string text(png.begin(), png.end());
  const size_t idat = text.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  for (size_t i = idat + 4; i < idat + 40 && i < png.size(); ++i) png[i] = 0xFF;
  std::FILE* f = std::fopen((dir / "f_0000.png").c_str(), "wb");
  ASSERT_TRUE(f);
  std::fwrite(png.data(), 1, png.size(), f);
  std::fclose(f);
  GstSourceOptions o;
  o.pipeline = FilesPipeline(dir, "appsink name=birdseye");
  GstSource source(o);
  SourceResult r;
  for (int i = 0; i < 20; ++i) {
    r = source.Next();
    if (r.status != SourceResult::Status::kIdle) break;
  }
  EXPECT_EQ(r.status, SourceResult::Status::kEnd);
  EXPECT_EQ(r.error.rfind("gst: ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("multifilesrc"), std::string::npos) << r.error;
  EXPECT_EQ(source.Next().status, SourceResult::Status::kEnd);
  // Through OpenSource the same pipeline is reopened: the node sees an outage, not an end.
  auto reopening = OpenSource("gst:" + o.pipeline + "?backoff=0.05&backoff_max=0.1", {});
  for (int i = 0; i < 20 && !reopening->health().reopening; ++i) EXPECT_EQ(reopening->Next().status, SourceResult::Status::kIdle);
  EXPECT_TRUE(reopening->health().reopening);
  EXPECT_NE(reopening->health().error.find("gst: "), std::string::npos) << reopening->health().error;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(reopening->Next().status, SourceResult::Status::kIdle);
  EXPECT_GE(reopening->health().reopens, 1u);
}

TEST(GstSource, TheSourceStringTakesDropAndReopenParameters) {
  // reopen=0: the pipeline's end is the source's end; every frame with drop=0.
  auto source = OpenSource("gst:videotestsrc num-buffers=5 ! video/x-raw,width=32,height=24,framerate=25/1?reopen=0&drop=0", {});
  EXPECT_NE(source->Describe().find("appsink name=birdseye"), std::string::npos) << source->Describe();
  int frames = 0;
  std::vector<int64_t> stamps;
  for (SourceResult r = source->Next(); r.status != SourceResult::Status::kEnd; r = source->Next()) {
    if (r.status != SourceResult::Status::kFrame) continue;
    EXPECT_EQ(r.frame.gray.type(), CV_8UC1);
    EXPECT_EQ(r.frame.gray.cols, 32);
    stamps.push_back(r.frame.t_capture_ns);
    ++frames;
  }
  EXPECT_EQ(frames, 5);
  for (size_t i = 0; i < stamps.size(); ++i) EXPECT_EQ(stamps[i] - stamps[0], static_cast<int64_t>(i) * 40'000'000) << i;
  // '?' inside a pipeline (a URI) stays part of it.
  const SourceSpec uri = ParseSourceSpec("gst:souphttpsrc location=http://cam/stream?id=2 ! jpegdec");
  EXPECT_EQ(uri.target, "souphttpsrc location=http://cam/stream?id=2 ! jpegdec");
  EXPECT_TRUE(uri.params.empty());
  const SourceSpec query = ParseSourceSpec("gst:libcamerasrc ! appsink?drop=0&reopen_after=2");
  EXPECT_EQ(query.target, "libcamerasrc ! appsink");
  EXPECT_FALSE(ParseGstSettings(query).drop);
  EXPECT_EQ(ParseReopenSettings(query).after_s, 2.0);
  EXPECT_TRUE(ParseReopenSettings(query).enabled);
}

}  // namespace
}  // namespace birdseye::node
