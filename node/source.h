#pragma once
// Frame sources for the node. File sources (images:, video:, sim:) deliver every frame in order;
// live sources (camera:, gst:) grab on their own thread and deliver the latest frame only.
//
// Source strings (KIND:TARGET[?key=value&...], parameters only where listed):
//   images:DIR                     every image of DIR (png jpg jpeg bmp pgm ppm tif tiff), sorted by name
//   video:PATH                     a video file, every frame
//   camera:/dev/video0[?width=1280&height=720&fps=30&exposure=-1&gain=G&autofocus=0&focus=F]
//                                  V4L2/USB camera via OpenCV (camera:0 for device index 0);
//                                  exposure, gain and focus (absolute) in the driver's units,
//                                  autofocus=0 turns continuous auto focus off
//   gst:PIPELINE[?drop=1]          a GStreamer pipeline (gst-launch syntax, libcamerasrc on a Pi)
//                                  read from its appsink named "birdseye"; without one,
//                                  "! videoconvert ! video/x-raw,format=GRAY8 ! appsink
//                                  name=birdseye" is appended. Capture times are the buffers'
//                                  (see node/gst_source.h). drop=0 delivers every frame (the
//                                  pipeline waits for the node) instead of the newest only. The
//                                  ?query is the text after the last '?' when it has no blank and
//                                  no '!' (so '?' inside the pipeline stays part of it)
//   camera: and gst: also take reopen=0|1 (default 1), reopen_after=S (no frame for S seconds
//                                  counts as a failure, default 5), backoff=S (first delay before
//                                  reopening, default 0.5) and backoff_max=S (the doubling stops
//                                  there, default 30): see node/reopening_source.h
//   sim:SCENE.yaml[?frames=N&live=1&start=NS&zone=NAME]  a simulated zone (birdseye-sim zone
//                                  writes SCENE.yaml) or one camera (zone=NAME) of a simulated
//                                  world; live=1 paces it as a camera on the wall clock from
//                                  start (wall ns of sim time 0; 0: the first frame)
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/pipeline/zone_pipeline.h"

namespace birdseye::node {

struct SourceOptions {
  double file_fps = 30;  // --file-fps: frame rate assigned to images: timestamps (and video: without one), Hz (0.01..10000)

  // False with the option and its accepted range in *why.
  bool Check(std::string* why = nullptr) const;
};

// The kinds of source, as typed before the colon.
enum class SourceKind { kImages, kVideo, kCamera, kGst, kSim };
// "images", "video", "camera", "gst", "sim".
std::string ToString(SourceKind kind);
// The kind for its name; nullopt for any other name.
std::optional<SourceKind> ParseSourceKind(const std::string& name);

// A source string taken apart; no file or device is touched.
struct SourceSpec {
  SourceKind kind = SourceKind::kImages;
  std::string target;                         // folder, file, device, pipeline or scene file
  std::map<std::string, std::string> params;  // ?key=value pairs (camera:, gst: and sim: only)
};
// Throws util::ConfigError naming the source string when it has no kind, an unknown kind, no
// target, or a parameter its kind does not take (the accepted ones listed).
SourceSpec ParseSourceSpec(const std::string& spec);

// camera: settings; unset ones are left to the driver.
struct CameraSettings {
  std::string device;            // path such as /dev/video0, or a number
  std::optional<int> index;      // the device as an index when it is all digits
  std::optional<int> width, height;  // px (1..16384)
  std::optional<double> fps;         // Hz (> 0, <= 1000)
  std::optional<double> exposure;    // V4L2 manual exposure in the driver's units (sets manual mode)
  std::optional<double> gain;        // V4L2 gain in the driver's units
  std::optional<bool> autofocus;     // V4L2 continuous auto focus on/off
  std::optional<double> focus;       // V4L2 absolute focus in the driver's units
};
// Throws util::ConfigError naming the source string and the parameter when a value is not a
// number or out of range. `spec` must be of kind kCamera.
CameraSettings ParseCameraSettings(const SourceSpec& spec);

// gst: settings.
struct GstSettings {
  std::string pipeline;  // gst-launch text as typed (without the ?query)
  bool drop = true;      // latest-frame policy (false: every frame, the pipeline waits)
};
// Throws util::ConfigError naming the source string and the parameter when a value is malformed.
// `spec` must be of kind kGst.
GstSettings ParseGstSettings(const SourceSpec& spec);

// Reopen parameters of live sources (camera:, gst:); unset ones keep ReopenOptions' defaults.
struct ReopenSettings {
  bool enabled = true;                  // reopen=0|1
  std::optional<double> after_s;        // reopen_after=S, s
  std::optional<double> backoff_s;      // backoff=S, s
  std::optional<double> backoff_max_s;  // backoff_max=S, s
};
// Throws util::ConfigError naming the source string and the parameter when a value is not a
// number or out of range. `spec` must be of kind kCamera or kGst.
ReopenSettings ParseReopenSettings(const SourceSpec& spec);

// sim: settings.
struct SimSettings {
  std::string scene_path;  // a scene (birdseye-sim zone) or world (kind: world) file
  int frames = 300;        // frames to deliver (-1: without end)
  bool live = false;       // pace as a camera on the wall clock
  int64_t start_ns = 0;    // wall time of sim time 0 (0: the first frame's), ns
  std::string zone;        // a world's camera (zone1..); "" for a scene file
};
// Throws util::ConfigError naming the source string and the parameter when a value is malformed.
// `spec` must be of kind kSim.
SimSettings ParseSimSettings(const SourceSpec& spec);

// What Next() produced.
// kIdle: a live source had no frame within its wait (about half a second); ask again.
struct SourceResult {
  enum class Status { kFrame, kEnd, kBadFrame, kIdle } status = Status::kEnd;
  pipeline::Frame frame;  // with kFrame
  std::string error;      // with kBadFrame: which input and why (the source carries on); with
                          // kEnd of a live source: why it stopped ("" at a normal end)
};

// A live source's health for NodeStatus.
struct SourceHealth {
  bool reopening = false;  // failed or silent, being reopened
  uint64_t reopens = 0;    // times reopened since start
  std::string error;       // why it last failed, while reopening; "" otherwise
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame (8-bit grey), the end, or a frame that could not be read. Live sources wait
  // about half a second for a frame, then return kIdle.
  virtual SourceResult Next() = 0;
  virtual bool live() const = 0;
  // Frames a live source grabbed but dropped under the latest-frame policy.
  virtual uint64_t dropped() const { return 0; }
  // Reopen state of a live source wrapped in a ReopeningSource; all clear for the others.
  virtual SourceHealth health() const { return {}; }
  virtual std::string Describe() const = 0;
};

// Opens a source from its string; throws util::ConfigError naming the source when the string
// is malformed (see ParseSourceSpec), the folder or file is missing, or the device or pipeline
// cannot be opened, and std::invalid_argument with Check()'s reason when the options fail it.
// camera: and gst: come wrapped in a ReopeningSource unless reopen=0.
std::unique_ptr<FrameSource> OpenSource(const std::string& spec, const SourceOptions& options);

}  // namespace birdseye::node
