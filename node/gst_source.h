#pragma once
// The gst: source: a GStreamer pipeline built with gst_parse_launch and read from its appsink
// through the GStreamer C API (not OpenCV's CAP_GSTREAMER), so that capture times come from the
// buffers rather than from the moment the node reads them.
//
// Capture time: the pipeline runs on its own GstSystemClock of type GST_CLOCK_TYPE_REALTIME
// (GStreamer's default system clock is CLOCK_MONOTONIC), so a buffer's clock time
// base_time + running_time(PTS) is CLOCK_REALTIME ns, the node's wall clock (util::WallNs),
// with no offset to estimate. Live sources put their capture instant in the PTS relative to the
// pipeline clock: libcamerasrc converts libcamera's SensorTimestamp (start of exposure,
// CLOCK_MONOTONIC) into it, v4l2src the driver's buffer timestamp. A buffer without a PTS gets
// the wall time at which it was pulled.
//
// Exposure: none is read, so frames carry exposure_s 0 and the node's --exposure-time applies.
// GStreamer buffers give PTS and duration (the frame interval, not the exposure); v4l2src
// attaches no exposure metadata, and libcamerasrc (libcamera 0.0.x in Debian 12) passes none
// of libcamera's per-request metadata (ExposureTime) downstream as a tag or a meta.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "node/source.h"

namespace birdseye::node {

struct GstSourceOptions {
  std::string pipeline;  // gst-launch text; its appsink named "birdseye" is read (appended when none is named so)
  bool drop = true;      // appsink max-buffers=1 drop=true: the newest frame only; false: every frame, the pipeline waits for Next()
  double wait_s = 0.5;   // Next() waits this long for a frame before returning kIdle, s (0.001..10)

  // False with the option and its accepted range in *why.
  bool Check(std::string* why = nullptr) const;
};

// The element name the gst: source reads from.
inline constexpr const char* kGstSinkName = "birdseye";

// `pipeline` unchanged when it names an element "birdseye" (name=birdseye), otherwise with
// "! videoconvert ! video/x-raw,format=GRAY8 ! appsink name=birdseye" appended. Pure.
std::string PipelineWithAppsink(const std::string& pipeline);

// The 8-bit grey image of a video frame from its first plane (`stride` bytes per row, >= the
// row's bytes): GRAY8 as is; the planar and semi-planar YUV formats (I420, YV12, NV12, NV21,
// Y42B, Y444) as their Y plane; YUY2/YVYU/UYVY as their Y samples; RGB, BGR and the 4-byte
// RGB formats (RGBx BGRx xRGB xBGR RGBA BGRA ARGB ABGR) through OpenCV's BT.601 grey weights.
// `format` is GStreamer's name (gst_video_format_to_string). A deep copy; nullopt for any other
// format. Pure.
std::optional<cv::Mat> GrayFromPlane(const std::string& format, int width, int height, const uint8_t* data, size_t stride);

// The caps the appsink is given when the pipeline leaves them unset: video/x-raw in the formats
// GrayFromPlane converts.
std::string GstSinkCaps();

// A running GStreamer pipeline. Next() pulls the appsink's newest sample (waiting up to
// options.wait_s), converts it to grey and stamps it with the buffer's capture time (see the top
// of this file). Frames dropped by the latest-frame policy or upstream are counted from gaps in
// the PTS sequence (a gap of k buffer durations: k - 1 dropped). An error on the bus or EOS ends
// the source: Next() returns kEnd with the error text ("" at EOS); nothing throws after the
// constructor. Not thread-safe: one reader.
class GstSource : public FrameSource {
 public:
  // Builds and starts the pipeline. Throws util::ConfigError naming "gst:PIPELINE" on a syntax
  // error or missing element, when the element "birdseye" is not an appsink, or when the
  // pipeline cannot be started (e.g. the camera is absent); std::invalid_argument with Check()'s
  // reason when the options fail it.
  explicit GstSource(const GstSourceOptions& options);
  ~GstSource() override;
  GstSource(const GstSource&) = delete;
  GstSource& operator=(const GstSource&) = delete;

  SourceResult Next() override;
  bool live() const override { return true; }
  uint64_t dropped() const override;
  std::string Describe() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace birdseye::node
