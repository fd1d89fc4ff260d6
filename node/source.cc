#include "node/source.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <vector>

#include <dlfcn.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/image_header.h"
#include "core/util/logging.h"
#include "node/frame_times.h"
#include "node/gst_source.h"
#include "node/latest_frame.h"
#include "node/reopening_source.h"

namespace birdseye::node {
namespace {

namespace fs = std::filesystem;
using util::ConfigError;

cv::Mat ToGray(const cv::Mat& m) {
  if (m.empty() || m.type() == CV_8UC1) return m;
  cv::Mat g;
  if (m.channels() == 3) cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  else if (m.channels() == 4) cv::cvtColor(m, g, cv::COLOR_BGRA2GRAY);
  else m.convertTo(g, CV_8U);
  if (g.depth() != CV_8U) g.convertTo(g, CV_8U);
  return g;
}

class ImagesSource : public FrameSource {
 public:
  ImagesSource(const std::string& dir, const SourceOptions& o) : dir_(dir), period_ns_(1e9 / o.file_fps) {
    if (!fs::is_directory(dir)) throw ConfigError(dir, "", "images: folder not found");
    static const std::vector<std::string> kExt = {".png", ".jpg", ".jpeg", ".bmp", ".pgm", ".ppm", ".tif", ".tiff"};
    for (const auto& e : fs::directory_iterator(dir)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (e.is_regular_file() && std::find(kExt.begin(), kExt.end(), ext) != kExt.end()) files_.push_back(e.path());
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty()) throw ConfigError(dir, "", "images: no image files (png, jpg, bmp, pgm, tif) in the folder");
    // DIR/times.csv, when there, stamps every frame (and orders them by time) instead of --file-fps.
    const fs::path times_path = fs::path(dir) / kFrameTimesFile;
    if (fs::exists(times_path)) {
      times_ = ReadFrameTimes(times_path.string());
      std::vector<std::string> names;
      for (const auto& f : files_) names.push_back(f.filename().string());
      CheckFrameTimesCover(times_, names, times_path.string());
      std::stable_sort(files_.begin(), files_.end(), [this](const fs::path& a, const fs::path& b) {
        return times_.at(a.filename().string()).t_capture_ns < times_.at(b.filename().string()).t_capture_ns;
      });
    }
  }
  SourceResult Next() override {
    SourceResult r;
    if (next_ >= files_.size()) return r;
    const fs::path& path = files_[next_];
    const uint64_t seq = next_++;
    cv::Mat m;
    std::string why;
    // The file is read once; the size from its header first: a huge image is refused before it is
    // decoded.
    // (read from the file, so that a huge BMP or PNM is not read into memory either).
    std::string bytes;
    bool decodable = util::CheckImageFile(path.string(), util::kMaxImagePixels, &why);
    if (decodable) {
      std::ifstream in(path, std::ios::binary);
      std::ostringstream read;
      if (in) read << in.rdbuf();
      bytes = read.str();
      decodable = in ? util::CheckImageBytes(bytes, util::kMaxImagePixels, &why) : util::Reject(&why, "cannot open the image file");
    }
    if (!decodable) {
      r.status = SourceResult::Status::kBadFrame;
      r.error = path.string() + ": unreadable image: " + why;
      r.frame.seq = seq;
      r.frame.source = path.filename().string();
      return r;
    }
    m = DecodeFrameImage(bytes);
    if (m.empty()) {
      r.status = SourceResult::Status::kBadFrame;
      r.error = path.string() + ": unreadable image (not a decodable image file)";
      r.frame.seq = seq;
      r.frame.source = path.filename().string();
      return r;
    }
    r.status = SourceResult::Status::kFrame;
    r.frame.gray = m;
    r.frame.seq = seq;
    r.frame.t_capture_ns = static_cast<int64_t>(seq * period_ns_);
    r.frame.source = path.filename().string();
    if (!times_.empty()) {
      const FrameTime& t = times_.at(r.frame.source);
      r.frame.t_capture_ns = t.t_capture_ns;
      r.frame.exposure_s = t.exposure_s;
    }
    return r;
  }
  bool live() const override { return false; }
  std::string Describe() const override {
    return "images:" + dir_ + " (" + std::to_string(files_.size()) + " files" + (times_.empty() ? "" : ", times from times.csv") + ")";
  }

 private:
  std::string dir_;
  double period_ns_;
  std::vector<fs::path> files_;
  std::map<std::string, FrameTime> times_;  // by file name; empty without times.csv
  size_t next_ = 0;
};

class VideoSource : public FrameSource {
 public:
  VideoSource(const std::string& path, const SourceOptions& o) : path_(path) {
    if (!fs::is_regular_file(path)) throw ConfigError(path, "", "video: file not found");
    // FFmpeg, then GStreamer. Not CAP_ANY: past those OpenCV goes on to gphoto2, which scans
    // the USB buses for cameras (about 1 s per try, and libgphoto2 leaks on every scan).
    if (!cap_.open(path, cv::CAP_FFMPEG) && !cap_.open(path, cv::CAP_GSTREAMER)) {
      throw ConfigError(path, "", "video: cannot open (unsupported or corrupt video)");
    }
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    period_ns_ = 1e9 / (fps > 0 ? fps : o.file_fps);
  }
  SourceResult Next() override {
    SourceResult r;
    cv::Mat m;
    if (!cap_.read(m) || m.empty()) return r;
    r.status = SourceResult::Status::kFrame;
    r.frame.gray = ToGray(m);
    r.frame.seq = seq_;
    r.frame.t_capture_ns = static_cast<int64_t>(seq_ * period_ns_);
    r.frame.source = fs::path(path_).filename().string() + "#" + std::to_string(seq_);
    ++seq_;
    return r;
  }
  bool live() const override { return false; }
  std::string Describe() const override { return "video:" + path_; }

 private:
  std::string path_;
  cv::VideoCapture cap_;
  double period_ns_ = 0;
  uint64_t seq_ = 0;
};

// A live OpenCV capture grabbed on its own thread into a LatestFrameSlot.
class LiveSource : public FrameSource {
 public:
  // exposure_s: every frame's exposure, s (0: not known).
  LiveSource(std::unique_ptr<cv::VideoCapture> cap, std::string name, double exposure_s)
      : cap_(std::move(cap)), name_(std::move(name)), exposure_s_(exposure_s) {
    thread_ = std::thread([this] { Grab(); });
  }
  ~LiveSource() override {
    stop_ = true;
    slot_.Close();
    if (thread_.joinable()) thread_.join();
  }
  SourceResult Next() override {
    SourceResult r;
    auto f = slot_.Take(std::chrono::milliseconds(500));
    if (f) {
      r.status = SourceResult::Status::kFrame;
      r.frame = std::move(*f);
    } else if (ended_) {
      r.error = name_ + ": no frame for 5 s";
    } else {
      r.status = SourceResult::Status::kIdle;
    }
    return r;
  }
  bool live() const override { return true; }
  uint64_t dropped() const override { return slot_.dropped(); }
  std::string Describe() const override { return name_; }

 private:
  void Grab() {
    uint64_t seq = 0;
    int failures = 0;
    while (!stop_) {
      cv::Mat m;
      if (!cap_->read(m) || m.empty()) {
        // A camera that stops delivering for ~5 s in a row has ended.
        if (++failures > 100) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      failures = 0;
      pipeline::Frame f;
      f.t_capture_ns = util::WallNs();
      f.exposure_s = exposure_s_;
      f.gray = ToGray(m);
      f.seq = seq++;
      f.source = name_;
      slot_.Put(std::move(f));
    }
    ended_ = true;
    slot_.Close();
  }
  std::unique_ptr<cv::VideoCapture> cap_;
  std::string name_;
  double exposure_s_ = 0;
  LatestFrameSlot slot_;
  std::atomic<bool> stop_{false}, ended_{false};
  std::thread thread_;
};

}  // namespace

cv::Mat DecodeFrameImage(const std::string& bytes) {
  if (bytes.empty() || bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max())) return {};
  // The size from the header first: no decoder allocates more than util::kMaxImagePixels.
  if (!util::CheckImageBytes(bytes, util::kMaxImagePixels, nullptr)) return {};
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    return cv::imdecode(raw, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    return {};
  }
}

bool SourceOptions::Check(std::string* why) const {
  if (file_fps >= 0.01 && file_fps <= 10000) return true;
  if (why) *why = "--file-fps: expected 0.01..10000 Hz, got " + fmt::format("{}", file_fps);
  return false;
}

namespace {

// The live source `open` makes, wrapped in a ReopeningSource unless reopen=0. The first open
// happens here, so a source that cannot be opened at start-up is a configuration error.
std::unique_ptr<FrameSource> Live(const SourceSpec& spec, const std::string& spec_text, const SourceOpener& open) {
  const ReopenSettings settings = ParseReopenSettings(spec);
  ReopenOptions options;
  if (settings.after_s) options.after_s = *settings.after_s;
  if (settings.backoff_s) options.backoff_s = *settings.backoff_s;
  if (settings.backoff_max_s) options.backoff_max_s = *settings.backoff_max_s;
  std::string why;
  if (!options.Check(&why)) throw ConfigError(spec_text, "", why);
  auto first = open();
  if (!settings.enabled) return first;
  return std::make_unique<ReopeningSource>(std::move(first), open, options);
}

std::unique_ptr<FrameSource> OpenCamera(const CameraSettings& c) {
  auto cap = std::make_unique<cv::VideoCapture>();
  const bool ok = c.index ? cap->open(*c.index, cv::CAP_V4L2) : cap->open(c.device, cv::CAP_V4L2);
  if (!ok) throw ConfigError(c.device, "", "camera: cannot open the device");
  if (c.width) cap->set(cv::CAP_PROP_FRAME_WIDTH, *c.width);
  if (c.height) cap->set(cv::CAP_PROP_FRAME_HEIGHT, *c.height);
  if (c.fps) cap->set(cv::CAP_PROP_FPS, *c.fps);
  // OpenCV's V4L2 back-end passes these through in the driver's units: exposure_time_absolute
  // (auto_exposure 1 = manual), gain, focus_automatic_continuous, focus_absolute.
  if (c.exposure) {
    cap->set(cv::CAP_PROP_AUTO_EXPOSURE, 1);  // V4L2 manual mode
    cap->set(cv::CAP_PROP_EXPOSURE, *c.exposure);
  }
  if (c.gain) cap->set(cv::CAP_PROP_GAIN, *c.gain);
  if (c.autofocus) cap->set(cv::CAP_PROP_AUTOFOCUS, *c.autofocus ? 1 : 0);
  if (c.focus) cap->set(cv::CAP_PROP_FOCUS, *c.focus);
  cap->set(cv::CAP_PROP_BUFFERSIZE, 1);
  // Exposure of the frames: known only when set by hand, since V4L2 defines exposure_time_absolute
  // in 100 us units; under auto exposure the driver's current value is not reliably readable per
  // frame (UVC cameras differ), so it stays unknown and the node's --exposure-time applies.
  // Not given to the frames yet: this source stamps a frame when OpenCV's read returns, after
  // the readout, not at the start of row 0's exposure, so adding exposure / 2 (or a readout
  // share) would move its detections the wrong way. Until the stamp follows the contract the
  // frames carry no exposure (0), and a zone readout_time / --readout-time should be 0 here.
  // (With the stamp fixed, a set exposure would be *c.exposure x kV4l2ExposureUnitS.)
  return std::make_unique<LiveSource>(std::move(cap), "camera:" + c.device, 0.0);
}

}  // namespace

std::unique_ptr<FrameSource> OpenSource(const std::string& spec_text, const SourceOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  const SourceSpec spec = ParseSourceSpec(spec_text);
  switch (spec.kind) {
    case SourceKind::kImages:
      return std::make_unique<ImagesSource>(spec.target, options);
    case SourceKind::kVideo:
      return std::make_unique<VideoSource>(spec.target, options);
    case SourceKind::kSim: {
      ParseSimSettings(spec);  // a malformed parameter is reported before the plugin is looked for
      const SourcePluginV1& plugin =
          LoadSourcePlugin(spec.kind, options.plugin_dirs.empty() ? SourcePluginDirs() : options.plugin_dirs, spec_text);
      return plugin.open(spec_text, spec, options);
    }
    case SourceKind::kCamera: {
      const CameraSettings c = ParseCameraSettings(spec);
      return Live(spec, spec_text, [c] { return OpenCamera(c); });
    }
    case SourceKind::kGst: {
      const GstSettings g = ParseGstSettings(spec);
      GstSourceOptions go;
      go.pipeline = g.pipeline;
      go.drop = g.drop;
      return Live(spec, spec_text, [go] { return std::make_unique<GstSource>(go); });
    }
  }
  std::abort();  // every kind is handled above
}

std::string SourcePluginFile(SourceKind kind) { return "birdseye-source-" + ToString(kind) + ".so"; }

std::vector<std::string> SourcePluginDirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("BIRDSEYE_PLUGIN_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const fs::path prefix = exe.parent_path().parent_path();
    dirs.push_back((prefix / "lib" / "birdseye").string());
    if (std::strlen(BIRDSEYE_PLUGIN_MULTIARCH) > 0) dirs.push_back((prefix / "lib" / BIRDSEYE_PLUGIN_MULTIARCH / "birdseye").string());
  }
  for (const char* fixed : {BIRDSEYE_PLUGIN_INSTALL_DIR, BIRDSEYE_PLUGIN_BUILD_DIR}) {  // the latter "" in packages
    if (*fixed != '\0' && std::find(dirs.begin(), dirs.end(), fixed) == dirs.end()) dirs.emplace_back(fixed);
  }
  return dirs;
}

const SourcePluginV1& LoadSourcePlugin(SourceKind kind, const std::vector<std::string>& dirs, const std::string& source) {
  const std::string file = SourcePluginFile(kind);
  const std::string name = ToString(kind);
  for (const auto& dir : dirs) {
    const fs::path path = fs::path(dir) / file;
    std::error_code error;
    if (!fs::is_regular_file(path, error)) continue;
    // Never closed: the sources it opens run its code until the process ends. RTLD_LOCAL keeps
    // its copies of the static libraries to itself.
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw ConfigError(source, "", name + ": cannot load the plugin " + path.string() + ": " + dlerror());
    const auto entry = reinterpret_cast<SourcePluginEntryV1>(dlsym(handle, kSourcePluginSymbolV1));
    if (!entry) throw ConfigError(source, "", name + ": " + path.string() + " exports no " + kSourcePluginSymbolV1 + "()");
    const SourcePluginV1* plugin = entry();
    if (!plugin || plugin->abi != kSourcePluginAbiV1 || !plugin->open) {
      throw ConfigError(source, "", name + ": " + path.string() + " is not a birdseye source plugin of ABI version " +
                                        std::to_string(kSourcePluginAbiV1) + " (rebuild it with this birdseye)");
    }
    if (!plugin->kind || name != plugin->kind) {
      throw ConfigError(source, "", name + ": " + path.string() + " serves " + (plugin->kind ? plugin->kind : "(none)") + ": sources");
    }
    BE_LOG_DEBUG("{}: source plugin {}", name, path.string());
    return *plugin;
  }
  std::string searched;
  for (const auto& dir : dirs) searched += (searched.empty() ? "" : ", ") + dir;
  throw ConfigError(source, "", name + ": needs the simulator plugin " + file + " (package birdseye-tools); searched: " +
                                    (searched.empty() ? "(no folder)" : searched));
}

}  // namespace birdseye::node
