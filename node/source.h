#pragma once
// Frame sources for the node. File sources (images:, video:, sim:) deliver every frame in order;
// live sources (camera:, gst:) grab on their own thread and deliver the latest frame only.
//
// Source strings:
//   images:DIR                     every image of DIR (png jpg jpeg bmp pgm ppm tif tiff), sorted by name
//   video:PATH                     a video file, every frame
//   camera:/dev/video0[?width=1280&height=720&fps=30&exposure=-1]   V4L2/USB camera via OpenCV
//   gst:PIPELINE                   a GStreamer pipeline ending in appsink (libcamerasrc on a Pi)
//   sim:SCENE.yaml[?frames=N&live=1]  a simulated zone (birdseye-sim zone writes SCENE.yaml); live=1
//                                  paces it as a camera on the wall clock
#include <memory>
#include <optional>
#include <string>

#include "core/pipeline/zone_pipeline.h"

namespace birdseye::node {

struct SourceOptions {
  double file_fps = 30;  // frame rate assigned to file sources' timestamps, Hz
  bool Check() const { return file_fps > 0; }
};

// What Next() produced.
struct SourceResult {
  enum class Status { kFrame, kEnd, kBadFrame } status = Status::kEnd;
  pipeline::Frame frame;  // with kFrame
  std::string error;      // with kBadFrame: which input and why (the source carries on)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame (8-bit grey), the end, or a frame that could not be read. Blocks for live
  // sources until a frame arrives.
  virtual SourceResult Next() = 0;
  virtual bool live() const = 0;
  // Frames a live source grabbed but dropped under the latest-frame policy.
  virtual uint64_t dropped() const { return 0; }
  virtual std::string Describe() const = 0;
};

// Opens a source from its string; throws util::ConfigError naming the source when the kind is
// unknown, the folder or file is missing, or the device cannot be opened.
std::unique_ptr<FrameSource> OpenSource(const std::string& spec, const SourceOptions& options);

}  // namespace birdseye::node
