#pragma once
// Frame sources for the node. File sources (images:, video:, sim:) deliver every frame in order;
// live sources (camera:, gst:) grab on their own thread and deliver the latest frame only.
//
// Source strings (KIND:TARGET[?key=value&...], parameters only where listed):
//   images:DIR                     every image of DIR (png jpg jpeg bmp pgm ppm tif tiff), sorted by name
//                                  and stamped seq / --file-fps; with DIR/times.csv (file,t[,exposure],
//                                  s: see node/frame_times.h) stamped with its times and exposures
//                                  instead, in time order (every image needs a row; errors name the line)
//   video:PATH                     a video file, every frame
//   camera:/dev/video0[?width=1280&height=720&fps=30&exposure=-1&gain=G&autofocus=0&focus=F]
//                                  V4L2/USB camera via OpenCV (camera:0 for device index 0);
//                                  exposure, gain and focus (absolute) in the driver's units,
//                                  autofocus=0 turns continuous auto focus off. Frames carry
//                                  no exposure: they are stamped when the read returns, after
//                                  the readout, not at the start of exposure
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
//                                  start (wall ns of sim time 0; 0: the first frame). Served by
//                                  the plugin birdseye-source-sim.so (see SourcePluginV1), so the
//                                  node does not link the renderer.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/pipeline/zone_pipeline.h"
#include "node/source_spec.h"

namespace birdseye::node {

// V4L2's unit of exposure_time_absolute (camera:?exposure=), s.
inline constexpr double kV4l2ExposureUnitS = 100e-6;

struct SourceOptions {
  double file_fps = 30;  // --file-fps: frame rate assigned to images: timestamps (without times.csv; and video: without one), Hz (0.01..10000)
  std::vector<std::string> plugin_dirs;  // folders searched for source plugins, in order (empty: SourcePluginDirs())

  // False with the option and its accepted range in *why.
  bool Check(std::string* why = nullptr) const;
};

// An image file's bytes (png jpg bmp pgm ppm tif: what images: reads) decoded to 8-bit gray;
// an empty Mat when they do not decode or their header gives more than util::kMaxImagePixels. Never throws; thread-safe.
cv::Mat DecodeFrameImage(const std::string& bytes);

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
// is malformed (see ParseSourceSpec), the folder or file is missing, the device or pipeline
// cannot be opened or the kind's plugin is not found (see LoadSourcePlugin), and
// std::invalid_argument with Check()'s reason when the options fail it. camera: and gst: come
// wrapped in a ReopeningSource unless reopen=0.
std::unique_ptr<FrameSource> OpenSource(const std::string& spec, const SourceOptions& options);

// The source plugin ABI, version 1. A kind the node does not link (sim:, which needs the
// renderer) is served by a shared module, birdseye-source-KIND.so, that exports the C function
// kSourcePluginSymbolV1 (a SourcePluginEntryV1) returning its SourcePluginV1. The module is
// built by the same compiler from the same sources as the node (it links the same static
// libraries), so C++ types and exceptions cross the boundary; spdlog is a shared library, so
// the module logs through the node's default logger. A loaded module stays loaded for the life
// of the process (its sources' code lives in it).
inline constexpr uint32_t kSourcePluginAbiV1 = 1;
inline constexpr char kSourcePluginSymbolV1[] = "birdseye_source_plugin_v1";
struct SourcePluginV1 {
  uint32_t abi = kSourcePluginAbiV1;  // kSourcePluginAbiV1; a module with another value is refused
  const char* kind = "";              // the kind it serves, as typed before the colon ("sim")
  // Opens `spec` (of `kind`, typed as `text`, its parameters already checked against the kind's
  // list); throws util::ConfigError naming `text` as OpenSource does. Thread-safe.
  std::unique_ptr<FrameSource> (*open)(const std::string& text, const SourceSpec& spec, const SourceOptions& options) = nullptr;
};
// The type of the exported entry point: returns the module's plugin (static storage).
using SourcePluginEntryV1 = const SourcePluginV1* (*)();

// The module file serving `kind`: "birdseye-source-sim.so".
std::string SourcePluginFile(SourceKind kind);
// Where plugins are looked for, in order: $BIRDSEYE_PLUGIN_DIR (when set and not empty), then
// relative to the running executable ../lib/birdseye and ../lib/<multiarch>/birdseye, then the
// installed libdir's birdseye/ folder and the build tree's plugin folder (both fixed at build
// time, so the demo and the tests work from the build tree).
std::vector<std::string> SourcePluginDirs();
// Loads the plugin serving `kind` from the first of `dirs` that holds its file. Throws
// util::ConfigError naming `source` when no folder holds it ("sim: needs the simulator plugin
// birdseye-source-sim.so (package birdseye-tools); searched: DIR, DIR"), when the file does not
// load (the loader's reason), or exports no entry point, another ABI or another kind.
// Thread-safe.
const SourcePluginV1& LoadSourcePlugin(SourceKind kind, const std::vector<std::string>& dirs, const std::string& source);

}  // namespace birdseye::node
