#include "node/gst_source.h"

#include <cmath>
#include <mutex>
#include <regex>
#include <stdexcept>
#include <vector>

#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <opencv2/imgproc.hpp>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"

namespace birdseye::node {
namespace {

const std::vector<std::string>& Formats() {
  static const std::vector<std::string> formats = {"GRAY8", "I420", "YV12", "NV12", "NV21", "Y42B", "Y444", "YUY2", "YVYU", "UYVY",
                                                   "RGB",   "BGR",  "RGBx", "BGRx", "xRGB", "xBGR", "RGBA", "BGRA", "ARGB", "ABGR"};
  return formats;
}

void InitGstreamer() {
  static std::once_flag once;
  static std::string failure;
  std::call_once(once, [] {
    GError* error = nullptr;
    if (!gst_init_check(nullptr, nullptr, &error)) {
      failure = error ? error->message : "gst_init failed";
      if (error) g_error_free(error);
    }
  });
  if (!failure.empty()) throw std::runtime_error("gst: cannot initialise GStreamer: " + failure);
}

// "ELEMENT: MESSAGE" of an error or warning message, with " (DEBUG)" when `debug_too`.
std::string MessageText(GstMessage* message, bool debug_too = true) {
  GError* error = nullptr;
  gchar* debug = nullptr;
  if (GST_MESSAGE_TYPE(message) == GST_MESSAGE_ERROR) gst_message_parse_error(message, &error, &debug);
  else gst_message_parse_warning(message, &error, &debug);
  std::string text = std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(message))) + ": " + (error ? error->message : "unknown error");
  if (debug && debug_too) text += " (" + std::string(debug) + ")";
  if (error) g_error_free(error);
  g_free(debug);
  return text;
}

}  // namespace

bool GstSourceOptions::Check(std::string* why) const {
  if (pipeline.empty()) return util::Reject(why, "gst: expected a pipeline after gst:");
  if (!(wait_s >= 0.001 && wait_s <= 10)) return util::Reject(why, "gst: wait: expected 0.001..10 s, got " + util::FormatNumber(wait_s));
  return true;
}

std::string PipelineWithAppsink(const std::string& pipeline) {
  static const std::regex named(std::string(R"((^|[\s!])name\s*=\s*"?)") + kGstSinkName + R"("?($|[\s!]))");
  if (std::regex_search(pipeline, named)) return pipeline;
  // A pipeline ending in an unnamed appsink gets the name; any other gets the appsink appended.
  static const std::regex last_appsink(R"((^|!)\s*appsink(\s|$)[^!]*$)");
  std::smatch m;
  if (std::regex_search(pipeline, m, last_appsink)) {
    const size_t at = pipeline.find("appsink", static_cast<size_t>(m.position(0))) + 7;
    return pipeline.substr(0, at) + " name=" + kGstSinkName + pipeline.substr(at);
  }
  return pipeline + " ! videoconvert ! video/x-raw,format=GRAY8 ! appsink name=" + kGstSinkName;
}

std::string GstSinkCaps() {
  std::string caps = "video/x-raw,format=(string){";
  for (size_t i = 0; i < Formats().size(); ++i) caps += (i ? "," : "") + Formats()[i];
  return caps + "}";
}

std::optional<cv::Mat> GrayFromPlane(const std::string& format, int width, int height, const uint8_t* data, size_t stride) {
  if (width <= 0 || height <= 0 || data == nullptr) return std::nullopt;
  auto plane = [&](int type) { return cv::Mat(height, width, type, const_cast<uint8_t*>(data), stride); };
  cv::Mat gray;
  if (format == "GRAY8" || format == "I420" || format == "YV12" || format == "NV12" || format == "NV21" || format == "Y42B" ||
      format == "Y444") {
    gray = plane(CV_8UC1).clone();
  } else if (format == "YUY2" || format == "YVYU" || format == "UYVY") {
    // Two bytes a pixel, Y first except in UYVY.
    cv::extractChannel(plane(CV_8UC2), gray, format == "UYVY" ? 1 : 0);
  } else if (format == "RGB") {
    cv::cvtColor(plane(CV_8UC3), gray, cv::COLOR_RGB2GRAY);
  } else if (format == "BGR") {
    cv::cvtColor(plane(CV_8UC3), gray, cv::COLOR_BGR2GRAY);
  } else if (format == "RGBx" || format == "RGBA") {
    cv::cvtColor(plane(CV_8UC4), gray, cv::COLOR_RGBA2GRAY);
  } else if (format == "BGRx" || format == "BGRA") {
    cv::cvtColor(plane(CV_8UC4), gray, cv::COLOR_BGRA2GRAY);
  } else if (format == "xRGB" || format == "ARGB" || format == "xBGR" || format == "ABGR") {
    // The padding or alpha byte first: bytes 1..3 as a 3-channel image.
    cv::Mat three(height, width, CV_8UC3);
    const int from_to[] = {1, 0, 2, 1, 3, 2};
    const cv::Mat four = plane(CV_8UC4);
    cv::mixChannels(&four, 1, &three, 1, from_to, 3);
    cv::cvtColor(three, gray, format[1] == 'R' ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
  } else {
    return std::nullopt;
  }
  return gray;
}

struct GstSource::Impl {
  GstSourceOptions options;
  std::string text;  // the pipeline as launched
  GstElement* pipeline = nullptr;
  GstElement* sink = nullptr;
  GstBus* bus = nullptr;
  std::string error;  // the first bus error
  bool ended = false;
  uint64_t seq = 0, dropped = 0;
  GstClockTime last_pts = GST_CLOCK_TIME_NONE;

  ~Impl() {
    if (pipeline) gst_element_set_state(pipeline, GST_STATE_NULL);
    if (bus) gst_object_unref(bus);
    if (sink) gst_object_unref(sink);
    if (pipeline) gst_object_unref(pipeline);
  }

  // Reads the bus without waiting: the first error ends the source, EOS is left to the appsink,
  // warnings are logged.
  void PollBus() {
    while (GstMessage* m = gst_bus_pop_filtered(bus, static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_WARNING))) {
      if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        if (error.empty()) {
          // The short text is the source's state; the element's debug detail goes to the log.
          error = "gst: " + MessageText(m, false);
          BE_LOG_DEBUG("gst: {}", MessageText(m));
        }
      } else {
        BE_LOG_WARN("gst: {}", MessageText(m));
      }
      gst_message_unref(m);
    }
  }

  SourceResult End() {
    SourceResult r;
    r.error = error;
    if (!ended) {
      ended = true;
      // No warning here: a ReopeningSource warns once per outage, node_run when the source ends.
      if (!error.empty()) BE_LOG_DEBUG("{}", error);
      gst_element_set_state(pipeline, GST_STATE_NULL);
    }
    return r;
  }
};

GstSource::GstSource(const GstSourceOptions& options) : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  InitGstreamer();
  Impl& s = *impl_;
  s.options = options;
  s.text = PipelineWithAppsink(options.pipeline);
  const std::string name = "gst:" + options.pipeline;
  GError* error = nullptr;
  GstElement* element = gst_parse_launch(s.text.c_str(), &error);
  if (error) {
    const std::string message = error->message;
    g_error_free(error);
    if (element) gst_object_unref(element);
    throw util::ConfigError(name, "", "cannot parse the pipeline: " + message);
  }
  if (!GST_IS_PIPELINE(element)) {
    gst_object_unref(element);
    throw util::ConfigError(name, "", "expected a pipeline of elements linked with '!'");
  }
  s.pipeline = element;
  s.sink = gst_bin_get_by_name(GST_BIN(s.pipeline), kGstSinkName);
  if (!s.sink || !GST_IS_APP_SINK(s.sink)) {
    throw util::ConfigError(name, "", std::string("the element named ") + kGstSinkName + " must be an appsink");
  }
  GstCaps* caps = gst_app_sink_get_caps(GST_APP_SINK(s.sink));
  if (caps) {
    gst_caps_unref(caps);
  } else {
    GstCaps* ours = gst_caps_from_string(GstSinkCaps().c_str());
    gst_app_sink_set_caps(GST_APP_SINK(s.sink), ours);
    gst_caps_unref(ours);
  }
  gst_app_sink_set_max_buffers(GST_APP_SINK(s.sink), 1);
  gst_app_sink_set_drop(GST_APP_SINK(s.sink), options.drop);
  // The pipeline clock is CLOCK_REALTIME: buffer clock times are wall times.
  GstClock* clock = GST_CLOCK(g_object_new(GST_TYPE_SYSTEM_CLOCK, "clock-type", GST_CLOCK_TYPE_REALTIME, nullptr));
  gst_object_ref_sink(clock);
  gst_pipeline_use_clock(GST_PIPELINE(s.pipeline), clock);
  gst_object_unref(clock);
  s.bus = gst_element_get_bus(s.pipeline);
  if (gst_element_set_state(s.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    s.PollBus();
    throw util::ConfigError(name, "", "cannot start the pipeline" + (s.error.empty() ? std::string() : ": " + s.error));
  }
}

GstSource::~GstSource() = default;

SourceResult GstSource::Next() {
  Impl& s = *impl_;
  if (s.ended) return s.End();
  s.PollBus();
  if (!s.error.empty()) return s.End();
  GstSample* sample = gst_app_sink_try_pull_sample(GST_APP_SINK(s.sink), static_cast<GstClockTime>(s.options.wait_s * 1e9));
  if (!sample) {
    s.PollBus();
    if (!s.error.empty() || gst_app_sink_is_eos(GST_APP_SINK(s.sink))) return s.End();
    SourceResult idle;
    idle.status = SourceResult::Status::kIdle;
    return idle;
  }
  const int64_t pulled_ns = util::WallNs();
  SourceResult r;
  r.frame.seq = s.seq++;
  r.frame.source = "gst#" + std::to_string(r.frame.seq);
  GstBuffer* buffer = gst_sample_get_buffer(sample);
  GstVideoInfo info;
  GstVideoFrame frame;
  if (!buffer || !gst_video_info_from_caps(&info, gst_sample_get_caps(sample))) {
    r.status = SourceResult::Status::kBadFrame;
    r.error = "gst: a sample without a buffer or video caps";
    gst_sample_unref(sample);
    return r;
  }
  if (!gst_video_frame_map(&frame, &info, buffer, GST_MAP_READ)) {
    r.status = SourceResult::Status::kBadFrame;
    r.error = "gst: cannot map a video buffer";
    gst_sample_unref(sample);
    return r;
  }
  const std::string format = gst_video_format_to_string(GST_VIDEO_INFO_FORMAT(&info));
  const auto gray = GrayFromPlane(format, GST_VIDEO_FRAME_WIDTH(&frame), GST_VIDEO_FRAME_HEIGHT(&frame),
                                  static_cast<const uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(&frame, 0)),
                                  static_cast<size_t>(GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0)));
  gst_video_frame_unmap(&frame);
  const GstClockTime pts = GST_BUFFER_PTS(buffer);
  GstClockTime duration = GST_BUFFER_DURATION(buffer);
  if (!GST_CLOCK_TIME_IS_VALID(duration) && GST_VIDEO_INFO_FPS_N(&info) > 0) {
    duration = gst_util_uint64_scale_int(GST_SECOND, GST_VIDEO_INFO_FPS_D(&info), GST_VIDEO_INFO_FPS_N(&info));
  }
  int64_t t_ns = pulled_ns;
  if (GST_CLOCK_TIME_IS_VALID(pts)) {
    const GstClockTime running = gst_segment_to_running_time(gst_sample_get_segment(sample), GST_FORMAT_TIME, pts);
    if (GST_CLOCK_TIME_IS_VALID(running)) t_ns = static_cast<int64_t>(gst_element_get_base_time(s.pipeline) + running);
    if (GST_CLOCK_TIME_IS_VALID(s.last_pts) && GST_CLOCK_TIME_IS_VALID(duration) && duration > 0 && pts > s.last_pts) {
      const double gap = static_cast<double>(pts - s.last_pts) / static_cast<double>(duration);
      const auto missing = static_cast<int64_t>(std::llround(gap)) - 1;
      if (missing > 0) s.dropped += static_cast<uint64_t>(missing);
    }
    s.last_pts = pts;
  }
  gst_sample_unref(sample);
  if (!gray) {
    r.status = SourceResult::Status::kBadFrame;
    r.error = "gst: unsupported pixel format " + format + " (the appsink takes " + GstSinkCaps() + ")";
    return r;
  }
  r.status = SourceResult::Status::kFrame;
  r.frame.gray = *gray;
  r.frame.t_capture_ns = t_ns;
  return r;
}

uint64_t GstSource::dropped() const { return impl_->dropped; }

std::string GstSource::Describe() const { return "gst:" + impl_->text; }

}  // namespace birdseye::node
