#pragma once
// The zone node's pipeline, free of any transport or camera: Feed(frame) detects tags on the raw
// frame, refines and undistorts only their corners, and maps robot tags into the polygon frame.
// Live cameras, video and image files, and the simulator all call the same Feed.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/field/field_layout.h"
#include "core/pipeline/capture_time.h"
#include "core/vision/corner_refiner.h"
#include "core/vision/tag_detector.h"
#include "core/vision/tag_mapper.h"
#include "core/vision/zone.h"

namespace birdseye::pipeline {

// One camera frame. gray: 8-bit single channel at the zone's image size.
struct Frame {
  cv::Mat gray;
  uint64_t seq = 0;          // sequence number from the source, starts at 0
  int64_t t_capture_ns = 0;  // capture time, ns (source clock: wall clock for live cameras): the
                             // start of row 0's exposure (libcamera's SensorTimestamp convention)
  std::string source;        // file name, device or "sim"
  double exposure_s = 0;     // this frame's exposure time, s, from the source's metadata; 0: not known
};

struct RobotDetection {
  int tag = 0;
  std::string robot;              // name from the field layout
  vision::TagPose pose;           // polygon frame
  vision::TagDetection detection; // raw libapriltag result (corners in raw pixels)
  vision::RefinedCorners corners; // refined corners, raw pixels and normalized
  // This detection's own capture instant, ns, the frame's clock: the frame's t_capture_ns +
  // the tag centre's raw-pixel row / (rows - 1) x readout + exposure / 2 (capture_time.h).
  int64_t t_capture_ns = 0;
};

struct ZoneFrameResult {
  uint64_t seq = 0;
  int64_t t_capture_ns = 0;
  std::string source;
  std::vector<RobotDetection> robots;  // sorted by tag id
  std::vector<int> known_tags;         // floor and landmark tags seen
  std::vector<vision::TagDetection> known_detections;  // their raw libapriltag results, in detection order
  std::vector<int> unknown_tags;       // tags in no list of the layout
  double detect_ms = 0;                // libapriltag time, ms
  double map_ms = 0;                   // refinement + mapping time, ms
};

enum class FeedError { kNone, kEmptyFrame, kNotGray8, kSizeMismatch };
std::string ToString(FeedError e);

struct ZonePipelineOptions {
  vision::TagDetectorOptions detector;
  vision::CornerRefinerOptions refiner;
  vision::MapperOptions mapper;
  CaptureTimingOptions timing;  // --readout-time, --exposure-time: each detection's instant
  // The detector's, refiner's, mapper's and timing's checks; *why from the first that fails.
  bool Check(std::string* why = nullptr) const {
    return detector.Check(why) && refiner.Check(why) && mapper.Check(why) && timing.Check(why);
  }
};

// Not thread-safe (one detector inside): one pipeline per camera thread.
class ZonePipeline {
 public:
  // The zone and layout are copied. Options must pass Check() (aborts otherwise).
  ZonePipeline(const vision::Zone& zone, const field::FieldLayout& layout,
               const ZonePipelineOptions& options);

  // Processes one frame. On error returns an empty result with *error set; never throws. Each
  // robot detection is stamped with its own instant: readout from options.timing (or the zone's
  // camera), exposure from the frame (or options.timing).
  ZoneFrameResult Feed(const Frame& frame, FeedError* error = nullptr);

  const vision::Zone& zone() const { return zone_; }
  const ZonePipelineOptions& options() const { return options_; }

 private:
  vision::Zone zone_;
  field::FieldLayout layout_;
  ZonePipelineOptions options_;
  vision::TagDetector detector_;
};

}  // namespace birdseye::pipeline
