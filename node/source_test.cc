#include "node/source.h"

#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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

TEST(DecodeFrameImage, EveryFormatToEightBitGrayAndGarbageToEmpty) {
  cv::Mat gray(6, 10, CV_8UC1);
  for (int i = 0; i < gray.rows * gray.cols; ++i) gray.data[i] = static_cast<uint8_t>(i * 4);
  for (const char* ext : {".png", ".bmp", ".pgm", ".tiff"}) {
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(cv::imencode(ext, gray, bytes)) << ext;
    const cv::Mat back = DecodeFrameImage(std::string(bytes.begin(), bytes.end()));
    ASSERT_EQ(back.type(), CV_8UC1) << ext;
    EXPECT_EQ(cv::norm(back, gray, cv::NORM_INF), 0) << ext;  // lossless formats
  }
  cv::Mat deep, color;
  gray.convertTo(deep, CV_16UC1, 256);
  cv::cvtColor(gray, color, cv::COLOR_GRAY2BGR);
  for (const cv::Mat& m : {deep, color}) {
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(cv::imencode(".png", m, bytes));
    const cv::Mat back = DecodeFrameImage(std::string(bytes.begin(), bytes.end()));
    ASSERT_EQ(back.type(), CV_8UC1);
    EXPECT_LE(cv::norm(back, gray, cv::NORM_INF), 1);
  }
  EXPECT_TRUE(DecodeFrameImage("").empty());
  EXPECT_TRUE(DecodeFrameImage("garbage, not an image").empty());
  EXPECT_TRUE(DecodeFrameImage(std::string("\x89PNG\r\n\x1a\n", 8) + "truncated").empty());
}

TEST(DecodeFrameImage, AnImageOverThePixelLimitIsRefusedFromItsHeader) {
  // 8200 x 8200 = 67.24 Mpx, just over util::kMaxImagePixels (64 Mi): a valid PNG OpenCV would
  // decode (a 67 MB Mat); 8183 rows (67.10 Mpx, under the limit) decode.
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(8200, 8200, CV_8UC1, cv::Scalar(7)), bytes));
  const std::string over(bytes.begin(), bytes.end());
  EXPECT_TRUE(DecodeFrameImage(over).empty());
  const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data());
  EXPECT_EQ(cv::imdecode(raw, cv::IMREAD_GRAYSCALE).cols, 8200) << "OpenCV alone decodes it: the check is ours";
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(8183, 8200, CV_8UC1, cv::Scalar(7)), bytes));  // 67 100 600 px
  EXPECT_EQ(DecodeFrameImage(std::string(bytes.begin(), bytes.end())).rows, 8183);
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
  expect("images:", "expected images:DIR");
  expect("camera:/dev/video0?widht=640", "camera:/dev/video0?widht=640: widht: unknown parameter of camera: sources, expected width, height, fps, exposure, gain, autofocus, focus, reopen, reopen_after, backoff or backoff_max");
  expect("camera:/nonexistent/video99", "/nonexistent/video99: camera: cannot open the device");
  expect("camera:/dev/video0?width=wide", "camera:/dev/video0: width: expected a width of 1..16384 px, got 'wide'");
  expect("gst:definitely-not-an-element ! appsink", "gst:definitely-not-an-element ! appsink: cannot parse the pipeline: no element");
  const fs::path corrupt = MakeDir("video_corrupt") / "clip.avi";
  std::ofstream(corrupt) << "RIFF but not really a video";
  expect("video:" + corrupt.string(), corrupt.string() + ": video: cannot open");
  expect("video:" + MakeDir("video_dir").string(), "video: file not found");
}

TEST(OpenSource, OptionsOutOfRangeNameTheOption) {
  SourceOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.file_fps = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--file-fps: expected 0.01..10000 Hz"), std::string::npos) << why;
  EXPECT_THROW(OpenSource("images:" + MakeDir("images_fps").string(), o), std::invalid_argument);
}

TEST(SourceKind, EveryKindRoundTripsThroughItsName) {
  const std::vector<std::pair<SourceKind, std::string>> kinds = {{SourceKind::kImages, "images"},
                                                                 {SourceKind::kVideo, "video"},
                                                                 {SourceKind::kCamera, "camera"},
                                                                 {SourceKind::kGst, "gst"},
                                                                 {SourceKind::kSim, "sim"}};
  for (const auto& [kind, name] : kinds) {
    EXPECT_EQ(ToString(kind), name);
    EXPECT_EQ(ParseSourceKind(name), kind) << name;
  }
  EXPECT_FALSE(ParseSourceKind("Images"));
  EXPECT_FALSE(ParseSourceKind(""));
  EXPECT_FALSE(ParseSourceKind("v4l2"));
}

TEST(ParseSourceSpec, SplitsParametersOnlyForKindsThatTakeThem) {
  const SourceSpec camera = ParseSourceSpec("camera:/dev/video2?width=1280&height=720&fps=30&exposure=-1");
  EXPECT_EQ(camera.kind, SourceKind::kCamera);
  EXPECT_EQ(camera.target, "/dev/video2");
  EXPECT_EQ(camera.params, (std::map<std::string, std::string>{{"width", "1280"}, {"height", "720"}, {"fps", "30"}, {"exposure", "-1"}}));
  // Folders, files and pipelines keep '?', '&' and ':' as they are.
  const SourceSpec images = ParseSourceSpec("images:/data/run?1&2");
  EXPECT_EQ(images.kind, SourceKind::kImages);
  EXPECT_EQ(images.target, "/data/run?1&2");
  EXPECT_TRUE(images.params.empty());
  const SourceSpec gst = ParseSourceSpec("gst:libcamerasrc ! video/x-raw,width=1280 ! appsink caps=a:b");
  EXPECT_EQ(gst.kind, SourceKind::kGst);
  EXPECT_EQ(gst.target, "libcamerasrc ! video/x-raw,width=1280 ! appsink caps=a:b");
  EXPECT_EQ(ParseSourceSpec("video:clip.mp4").kind, SourceKind::kVideo);
  EXPECT_THROW(ParseSourceSpec("sim:scene.yaml?frame=3"), util::ConfigError);
  EXPECT_THROW(ParseSourceSpec("camera:?width=3"), util::ConfigError);
}

TEST(ParseCameraSettings, DevicePathOrIndexAndCheckedNumbers) {
  const CameraSettings c = ParseCameraSettings(ParseSourceSpec("camera:/dev/video0?width=1280&height=720&fps=7.5&exposure=120"));
  EXPECT_EQ(c.device, "/dev/video0");
  EXPECT_FALSE(c.index);
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 720);
  EXPECT_EQ(c.fps, 7.5);
  EXPECT_EQ(c.exposure, 120.0);
  const CameraSettings plain = ParseCameraSettings(ParseSourceSpec("camera:3"));
  EXPECT_EQ(plain.index, 3);
  EXPECT_FALSE(plain.width || plain.height || plain.fps || plain.exposure);
  auto error = [](const std::string& spec) {
    try {
      ParseCameraSettings(ParseSourceSpec(spec));
    } catch (const util::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("camera:0?width=0"), "camera:0: width: expected a width of 1..16384 px, got '0'");
  EXPECT_EQ(error("camera:0?height=7.5"), "camera:0: height: expected a height of 1..16384 px, got '7.5'");
  EXPECT_EQ(error("camera:0?fps=-30"), "camera:0: fps: expected a frame rate in (0, 1000] Hz, got '-30'");
  EXPECT_EQ(error("camera:0?fps="), "camera:0: fps: expected a frame rate in (0, 1000] Hz, got ''");
  EXPECT_EQ(error("camera:0?exposure=nan"), "camera:0: exposure: expected a number (the driver's exposure units), got 'nan'");
}

TEST(ParseSimSettings, DefaultsAndEveryParameter) {
  const SimSettings d = ParseSimSettings(ParseSourceSpec("sim:scene.yaml"));
  EXPECT_EQ(d.scene_path, "scene.yaml");
  EXPECT_EQ(d.frames, 300);
  EXPECT_FALSE(d.live);
  EXPECT_EQ(d.start_ns, 0);
  EXPECT_EQ(d.zone, "");
  // A wall-clock start keeps every nanosecond (a double would round it to 256 ns).
  const SimSettings s = ParseSimSettings(ParseSourceSpec("sim:w.yaml?zone=zone4&live=1&start=1781234567890123457&frames=-1"));
  EXPECT_EQ(s.scene_path, "w.yaml");
  EXPECT_EQ(s.zone, "zone4");
  EXPECT_TRUE(s.live);
  EXPECT_EQ(s.start_ns, 1781234567890123457);
  EXPECT_EQ(s.frames, -1);
  EXPECT_THROW(ParseSimSettings(ParseSourceSpec("sim:w.yaml?live=yes")), util::ConfigError);
  EXPECT_THROW(ParseSimSettings(ParseSourceSpec("sim:w.yaml?live=2")), util::ConfigError);
  EXPECT_THROW(ParseSimSettings(ParseSourceSpec("sim:w.yaml?frames=-2")), util::ConfigError);
  EXPECT_THROW(ParseSimSettings(ParseSourceSpec("sim:w.yaml?start=-5")), util::ConfigError);
}

TEST(ImagesSource, ImageFilesByExtensionOnlyAnyCaseAndEmptyFilesReported) {
  const fs::path dir = MakeDir("images_kinds");
  cv::imwrite((dir / "a.PNG").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(10)));
  cv::imwrite((dir / "b.pgm").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(20)));
  std::ofstream(dir / "c.jpg");  // empty
  fs::create_directories(dir / "d.png");  // a folder, not an image
  cv::imwrite((dir / "e.png").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(30)));
  fs::copy_file(dir / "e.png", dir / "f.png.bak");
  auto source = OpenSource("images:" + dir.string(), {});
  EXPECT_EQ(source->Describe(), "images:" + dir.string() + " (4 files)");
  std::vector<std::string> frames, bad;
  std::vector<double> levels;
  for (SourceResult r = source->Next(); r.status != SourceResult::Status::kEnd; r = source->Next()) {
    if (r.status == SourceResult::Status::kBadFrame) {
      bad.push_back(r.error);
      continue;
    }
    frames.push_back(r.frame.source);
    levels.push_back(cv::mean(r.frame.gray)[0]);
  }
  EXPECT_EQ(frames, (std::vector<std::string>{"a.PNG", "b.pgm", "e.png"}));
  EXPECT_EQ(levels, (std::vector<double>{10, 20, 30}));
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_EQ(bad[0], (dir / "c.jpg").string() + ": unreadable image: not an image (too short for any header)");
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

namespace birdseye::node {
namespace {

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

namespace birdseye::node {
namespace {

TEST(ParseCameraSettings, ControlsAndReopenParameters) {
  const SourceSpec spec = ParseSourceSpec("camera:/dev/video0?exposure=300&gain=16&autofocus=0&focus=120&reopen_after=3&backoff=1&backoff_max=8");
  const CameraSettings c = ParseCameraSettings(spec);
  EXPECT_EQ(c.exposure, 300.0);
  EXPECT_EQ(c.gain, 16.0);
  EXPECT_EQ(c.autofocus, false);
  EXPECT_EQ(c.focus, 120.0);
  const ReopenSettings r = ParseReopenSettings(spec);
  EXPECT_TRUE(r.enabled);
  EXPECT_EQ(r.after_s, 3.0);
  EXPECT_EQ(r.backoff_s, 1.0);
  EXPECT_EQ(r.backoff_max_s, 8.0);
  const CameraSettings plain = ParseCameraSettings(ParseSourceSpec("camera:0"));
  EXPECT_FALSE(plain.gain || plain.autofocus || plain.focus);
  EXPECT_FALSE(ParseReopenSettings(ParseSourceSpec("camera:0?reopen=0")).enabled);
  auto error = [](const std::string& spec) {
    try {
      const SourceSpec s = ParseSourceSpec(spec);
      ParseCameraSettings(s);
      ParseReopenSettings(s);
    } catch (const util::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("camera:0?autofocus=2"), "camera:0: autofocus: expected 0 (off) or 1 (on), got '2'");
  EXPECT_EQ(error("camera:0?gain=high"), "camera:0: gain: expected a number (the driver's gain units), got 'high'");
  EXPECT_EQ(error("camera:0?reopen_after=0"), "camera:0: reopen_after: expected 0.1..3600 s, got '0'");
  EXPECT_EQ(error("camera:0?reopen=yes"), "camera:0: reopen: expected 0 (end with the source) or 1 (reopen it), got 'yes'");
  // backoff_max below backoff is caught when the source opens, naming the source string.
  try {
    OpenSource("camera:/nonexistent/video9?backoff=5&backoff_max=1", {});
    ADD_FAILURE() << "no error";
  } catch (const util::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "camera:/nonexistent/video9?backoff=5&backoff_max=1: backoff_max: expected backoff (5)..3600 s, got 1");
  }
}

}  // namespace
}  // namespace birdseye::node
