#pragma once
// Source strings taken apart (KIND:TARGET[?key=value&...], the forms node/source.h lists) and
// each kind's parameters checked, touching no file or device. Apart from the sources themselves
// so that a source plugin (birdseye-source-sim.so) parses its settings without linking the
// node's pipeline.
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace birdseye::node {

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

}  // namespace birdseye::node
