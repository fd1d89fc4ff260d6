#include "node/source.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <map>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "node/latest_frame.h"
#include "sim/scene.h"
#include "sim/world.h"
#include "core/util/clock.h"

#include <fstream>
#include <functional>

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

// "path?key=value&key=value" -> path and parameters.
std::string SplitQuery(const std::string& s, std::map<std::string, std::string>* params) {
  const auto q = s.find('?');
  if (q == std::string::npos) return s;
  std::string rest = s.substr(q + 1);
  size_t start = 0;
  while (start <= rest.size()) {
    const auto amp = rest.find('&', start);
    const std::string kv = rest.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
    const auto eq = kv.find('=');
    if (!kv.empty()) (*params)[kv.substr(0, eq)] = eq == std::string::npos ? "" : kv.substr(eq + 1);
    if (amp == std::string::npos) break;
    start = amp + 1;
  }
  return s.substr(0, q);
}

double NumberParam(const std::map<std::string, std::string>& p, const std::string& key, double fallback,
                   const std::string& spec) {
  const auto it = p.find(key);
  if (it == p.end()) return fallback;
  try {
    size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used != it->second.size()) throw std::invalid_argument(key);
    return v;
  } catch (const std::exception&) {
    throw ConfigError(spec, key, "expected a number, got '" + it->second + "'");
  }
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
  }
  SourceResult Next() override {
    SourceResult r;
    if (next_ >= files_.size()) return r;
    const fs::path& path = files_[next_];
    const uint64_t seq = next_++;
    cv::Mat m;
    try {
      m = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception& e) {
      m.release();
    }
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
    return r;
  }
  bool live() const override { return false; }
  std::string Describe() const override { return "images:" + dir_ + " (" + std::to_string(files_.size()) + " files)"; }

 private:
  std::string dir_;
  double period_ns_;
  std::vector<fs::path> files_;
  size_t next_ = 0;
};

class VideoSource : public FrameSource {
 public:
  VideoSource(const std::string& path, const SourceOptions& o) : path_(path) {
    if (!fs::is_regular_file(path)) throw ConfigError(path, "", "video: file not found");
    if (!cap_.open(path)) throw ConfigError(path, "", "video: cannot open (unsupported or corrupt video)");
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
  LiveSource(std::unique_ptr<cv::VideoCapture> cap, std::string name) : cap_(std::move(cap)), name_(std::move(name)) {
    thread_ = std::thread([this] { Grab(); });
  }
  ~LiveSource() override {
    stop_ = true;
    slot_.Close();
    if (thread_.joinable()) thread_.join();
  }
  SourceResult Next() override {
    SourceResult r;
    while (true) {
      auto f = slot_.Take(std::chrono::milliseconds(500));
      if (f) {
        r.status = SourceResult::Status::kFrame;
        r.frame = std::move(*f);
        return r;
      }
      if (ended_) return r;
    }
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
  LatestFrameSlot slot_;
  std::atomic<bool> stop_{false}, ended_{false};
  std::thread thread_;
};

// A simulated zone. File-like by default (every frame in order, sim timestamps); with live=1 it
// behaves as a camera: frames at the scene's rate on the wall clock, the world rendered at the
// moment of capture, frames it was too slow for skipped and counted as dropped.
class SimSource : public FrameSource {
 public:
  using Robots = std::function<std::vector<sim::RobotState>(double)>;
  SimSource(sim::ZoneScene scene, Robots robots, int frames, bool live, int64_t start_ns, const std::string& path)
      : scene_(std::move(scene)),
        renderer_(scene_.camera, scene_.polygon_from_camera, scene_.layout, scene_.options.render),
        robots_(std::move(robots)), frames_(frames), live_(live), path_(path), start_ns_(start_ns) {}
  SourceResult Next() override {
    SourceResult r;
    if (frames_ >= 0 && static_cast<int>(seq_) >= frames_) return r;
    const double period = 1.0 / scene_.options.fps;
    double t = seq_ * period;
    if (live_) {
      if (start_ns_ == 0) start_ns_ = util::WallNs();
      // The next frame slot not yet past; slots missed while rendering are dropped.
      const double now = (util::WallNs() - start_ns_) * 1e-9;  // negative before the start
      const double next = std::max(0.0, std::ceil(now / period - 1e-9));
      uint64_t slot = static_cast<uint64_t>(next);
      if (slot < seq_) slot = seq_;
      dropped_ += slot - seq_;
      seq_ = slot;
      if (frames_ >= 0 && static_cast<int>(seq_) >= frames_) return r;
      t = seq_ * period;
      const int64_t due = start_ns_ + static_cast<int64_t>(t * 1e9);
      const int64_t wait = due - util::WallNs();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    }
    r.status = SourceResult::Status::kFrame;
    r.frame.gray = renderer_.Render(robots_(t), seq_);
    r.frame.seq = seq_;
    r.frame.t_capture_ns = live_ ? start_ns_ + static_cast<int64_t>(t * 1e9) : static_cast<int64_t>(t * 1e9);
    r.frame.source = "sim#" + std::to_string(seq_);
    ++seq_;
    return r;
  }
  bool live() const override { return live_; }
  uint64_t dropped() const override { return dropped_; }
  std::string Describe() const override { return "sim:" + path_ + (live_ ? " (live)" : ""); }

 private:
  sim::ZoneScene scene_;
  sim::ZoneRenderer renderer_;
  Robots robots_;
  int frames_;
  bool live_;
  std::string path_;
  uint64_t seq_ = 0, dropped_ = 0;
  int64_t start_ns_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> OpenSource(const std::string& spec, const SourceOptions& options) {
  if (!options.Check()) throw ConfigError("--source", "", "file_fps must be positive");
  const auto colon = spec.find(':');
  if (colon == std::string::npos) {
    throw ConfigError(spec, "", "source needs a kind: images:DIR, video:PATH, camera:DEVICE, gst:PIPELINE or sim:SCENE");
  }
  const std::string kind = spec.substr(0, colon), rest = spec.substr(colon + 1);
  if (kind == "images") return std::make_unique<ImagesSource>(rest, options);
  if (kind == "video") return std::make_unique<VideoSource>(rest, options);
  if (kind == "sim") {
    std::map<std::string, std::string> p;
    const std::string path = SplitQuery(rest, &p);
    const int frames = static_cast<int>(NumberParam(p, "frames", 300, spec));
    const bool live = NumberParam(p, "live", 0, spec) != 0;
    // start: the wall time (ns) of sim time 0, shared by every zone of a world.
    const int64_t start = static_cast<int64_t>(NumberParam(p, "start", 0, spec));
    std::ifstream probe(path);
    std::string text((std::istreambuf_iterator<char>(probe)), std::istreambuf_iterator<char>());
    if (text.find("kind: world") != std::string::npos) {
      auto world = std::make_shared<sim::World>(sim::MakeWorld(sim::LoadWorldOptions(path)));
      const std::string zone = p.count("zone") ? p.at("zone") : "";
      size_t index = world->cameras.size();
      for (size_t i = 0; i < world->cameras.size(); ++i) {
        if (world->cameras[i].name == zone) index = i;
      }
      if (index == world->cameras.size()) {
        throw ConfigError(spec, "zone", "a world source needs zone=NAME of one of its " + std::to_string(world->cameras.size()) + " cameras (zone1..)");
      }
      return std::make_unique<SimSource>(sim::CameraScene(*world, index), [world](double t) { return sim::WorldRobotsAt(*world, t); },
                                         frames, live, start, path);
    }
    auto scene = sim::MakeZoneScene(sim::LoadSceneOptions(path));
    auto robots = [scene](double t) { return sim::RobotsAt(scene, t); };
    return std::make_unique<SimSource>(scene, robots, frames, live, start, path);
  }
  if (kind == "camera") {
    std::map<std::string, std::string> p;
    const std::string device = SplitQuery(rest, &p);
    auto cap = std::make_unique<cv::VideoCapture>();
    const bool numeric = !device.empty() && std::all_of(device.begin(), device.end(), ::isdigit);
    const bool ok = numeric ? cap->open(std::stoi(device), cv::CAP_V4L2) : cap->open(device, cv::CAP_V4L2);
    if (!ok) throw ConfigError(device, "", "camera: cannot open the device");
    if (p.count("width")) cap->set(cv::CAP_PROP_FRAME_WIDTH, NumberParam(p, "width", 0, spec));
    if (p.count("height")) cap->set(cv::CAP_PROP_FRAME_HEIGHT, NumberParam(p, "height", 0, spec));
    if (p.count("fps")) cap->set(cv::CAP_PROP_FPS, NumberParam(p, "fps", 0, spec));
    if (p.count("exposure")) {
      cap->set(cv::CAP_PROP_AUTO_EXPOSURE, 1);  // V4L2 manual mode
      cap->set(cv::CAP_PROP_EXPOSURE, NumberParam(p, "exposure", 0, spec));
    }
    cap->set(cv::CAP_PROP_BUFFERSIZE, 1);
    return std::make_unique<LiveSource>(std::move(cap), "camera:" + device);
  }
  if (kind == "gst") {
    auto cap = std::make_unique<cv::VideoCapture>();
    if (!cap->open(rest, cv::CAP_GSTREAMER)) {
      throw ConfigError(spec, "", "gst: cannot open the pipeline (it must end in appsink; is OpenCV built with GStreamer?)");
    }
    return std::make_unique<LiveSource>(std::move(cap), "gst");
  }
  throw ConfigError(spec, "", "unknown source kind '" + kind + "', expected images, video, camera, gst or sim");
}

}  // namespace birdseye::node
