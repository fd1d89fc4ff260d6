#include "core/pipeline/zone_pipeline.h"

#include <chrono>
#include <cstdlib>

namespace birdseye::pipeline {

std::string ToString(FeedError e) {
  switch (e) {
    case FeedError::kNone: return "none";
    case FeedError::kEmptyFrame: return "empty frame";
    case FeedError::kNotGray8: return "frame is not 8-bit single channel";
    case FeedError::kSizeMismatch: return "frame size differs from the zone's camera image size";
  }
  return "unknown";
}

ZonePipeline::ZonePipeline(const vision::Zone& zone, const field::FieldLayout& layout,
                           const ZonePipelineOptions& options)
    : zone_(zone), layout_(layout), options_(options), detector_(options.detector) {
  if (!options.Check()) std::abort();
}

ZoneFrameResult ZonePipeline::Feed(const Frame& frame, FeedError* error) {
  using Clock = std::chrono::steady_clock;
  ZoneFrameResult result;
  result.seq = frame.seq;
  result.t_capture_ns = frame.t_capture_ns;
  result.source = frame.source;
  FeedError e = FeedError::kNone;
  if (frame.gray.empty()) e = FeedError::kEmptyFrame;
  else if (frame.gray.type() != CV_8UC1) e = FeedError::kNotGray8;
  else if (frame.gray.cols != zone_.camera.width || frame.gray.rows != zone_.camera.height) e = FeedError::kSizeMismatch;
  if (error) *error = e;
  if (e != FeedError::kNone) return result;

  const FrameTiming timing = TimingOf(options_.timing, zone_.camera, frame.exposure_s);
  const auto t0 = Clock::now();
  const auto detections = detector_.Detect(frame.gray);
  const auto t1 = Clock::now();
  for (const auto& d : detections) {
    const field::Robot* robot = layout_.FindRobot(d.id);
    if (!robot) {
      if (layout_.KnownTagCorners(d.id)) {
        result.known_tags.push_back(d.id);
        result.known_detections.push_back(d);
      } else {
        result.unknown_tags.push_back(d.id);
      }
      continue;
    }
    const auto corners = vision::RefineCorners(frame.gray, zone_.camera, d, options_.refiner);
    if (!corners) continue;
    const auto pose = vision::MapRobotTag(zone_, corners->normalized, robot->height, options_.mapper);
    if (!pose) continue;
    const int64_t t = RowInstantNs(frame.t_capture_ns, TagCentreRow(corners->pixels), timing);
    result.robots.push_back({d.id, robot->name, *pose, d, *corners, t});
  }
  const auto t2 = Clock::now();
  result.detect_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  result.map_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  return result;
}

}  // namespace birdseye::pipeline
