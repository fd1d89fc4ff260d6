#pragma once
// The camera-moved check: does the zone's registration still hold? Fed each frame's gray image
// and its floor and landmark tag detections, it refines those tags' corners on a few frames a
// second, pools them per tag over a sliding window (a tag hidden by a robot for a while still
// counts from its other frames; each tag weighs as its mean corners, however often it was seen),
// and registers the camera on the pooled corners, starting from the zone's pose. The drift is
// the live pose against the zone's: the camera centre shift, the floor shift a robot would see,
// and the reprojection of the pooled corners through the zone's pose.
//
// Pure: no clock, no I/O; frame times are the clock. Not thread-safe; one per camera thread.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/field/field_layout.h"
#include "core/messages/messages.h"
#include "core/vision/corner_refiner.h"
#include "core/vision/registration.h"
#include "core/vision/tag_detector.h"
#include "core/vision/zone.h"

namespace birdseye::node {

struct DriftOptions {
  double rate_hz = 2;            // --drift-rate: frames a second whose tags are refined and pooled, Hz (0: no drift check)
  double window_s = 10;          // --drift-window: pooled corners older than this are dropped, s
  int min_tags = 3;              // --drift-min-tags: fewest pooled tags (agreeing with the live pose) for a drift figure
  double threshold_mm = 3;       // --moved-threshold: floor drift past which --auto-reregister adopts the live pose, mm
  bool auto_reregister = false;  // --auto-reregister: adopt a well-determined live pose past the threshold
  double max_live_rms_px = 0.5;  // adoption: pooled corners' RMS reprojection through the live pose below this, px
  double max_scatter_px = 0.3;   // adoption: pooled samples' RMS scatter about their tag's mean below this, px
                                 // (a window holding frames from before and after a bump scatters more)
  double inlier_px = 2.0;        // a pooled tag whose RMS reprojection through the live pose exceeds this is left out, px
  int grid = 12;                 // the floor-shift grid: grid x grid image points, each cast to the floor
  vision::CornerRefinerOptions refiner;  // as the pipeline's (--refine)
  // False with *why naming the option as typed (--drift-rate, ...) and its range.
  bool Check(std::string* why = nullptr) const;
};

// The options as "name=value" pairs under their flag names, for the start-up log.
std::string ToString(const DriftOptions& options);

// options with the pipeline's corner refiner (so that the drift check refines as the robots are).
DriftOptions WithRefiner(DriftOptions options, const vision::CornerRefinerOptions& refiner);

// The latest check's figures.
struct DriftReport {
  int64_t t_ns = 0;              // time of the frame checked (the source's clock)
  uint32_t tags = 0;             // pooled tags used; 0: drift not measured (fewer than min_tags), ignore the figures
  double drift_mm = 0;           // camera centre shift, live against the zone's pose, mm
  double drift_floor_mm = 0;     // RMS over the floor grid of the floor shift between the two poses, mm
  double drift_px = 0;           // RMS reprojection of the pooled corners through the zone's pose, px
  double live_rms_px = 0;        // ... through the live pose, px
  double scatter_px = 0;         // RMS distance of the pooled samples' corners from their tag's mean, px
  uint64_t samples = 0;          // corner samples (tag sightings) in the window
  geometry::Isometry3 polygon_from_camera_live = geometry::Isometry3::Identity();  // the live pose
};

// RMS, over a grid x grid lattice of image points (cell centres) whose rays meet the floor
// (z = 0 of the polygon frame) in front of the camera under both poses, of the distance between
// the floor point through `a` and through `b`, mm: the position error a robot on the floor gets
// when it is mapped through `a` while the camera is at `b`. 0 when no point meets the floor.
double FloorShiftRmsMm(const geometry::CameraModel& camera, const geometry::Isometry3& polygon_from_camera_a,
                       const geometry::Isometry3& polygon_from_camera_b, int grid = 12);

// Fills NodeStatus' drift_mm, drift_floor_mm, drift_px, drift_tags (0 and zero figures when not
// measured) and reregistrations.
void FillDrift(const DriftReport& report, uint64_t reregistrations, messages::NodeStatus* status);

class DriftMonitor {
 public:
  // Copies the zone and layout. Options must pass Check() (aborts otherwise).
  DriftMonitor(const vision::Zone& zone, const field::FieldLayout& layout, const DriftOptions& options);

  // One frame: gray is the raw 8-bit frame of the zone's size, known the libapriltag detections
  // of its floor and landmark tags (ZoneFrameResult::known_detections), t_ns its capture time.
  // Samples the frame when --drift-rate is due, then checks. True when it checked (report()
  // changed). A frame time earlier than the window's newest sample (a source restarted)
  // empties the window. Never throws.
  bool Feed(const cv::Mat& gray, const std::vector<vision::TagDetection>& known, int64_t t_ns);

  // The latest check (tags == 0 before the first one with enough tags).
  const DriftReport& report() const { return report_; }

  // True when --auto-reregister is set and the latest check is past --moved-threshold and well
  // determined: at least --drift-min-tags tags, live RMS below max_live_rms_px, and the window
  // steady (scatter below max_scatter_px, so it holds frames of one mounting only).
  bool ShouldReregister() const;

  // The zone with the live pose adopted: a full registration (vision::RegisterCamera) on the
  // pooled corners, its pose, homography, tags, residuals and a new calibration_id; nullopt
  // with *why when it fails or disagrees with the live pose by more than a tenth of the threshold.
  std::optional<vision::Zone> Reregistered(std::string* why) const;

  // Uses `zone` as the reference from now on and empties the window (after an adoption).
  void Reset(const vision::Zone& zone);

  const vision::Zone& zone() const { return zone_; }

 private:
  struct Sample {
    int64_t t_ns = 0;
    std::array<Eigen::Vector2d, 4> pixels;  // refined corners, raw px
  };
  // Pooled tags: id, mean raw-pixel corners.
  std::vector<vision::ObservedTag> Pooled() const;
  void Check(int64_t t_ns);

  vision::Zone zone_;
  field::FieldLayout layout_;
  DriftOptions options_;
  std::map<int, std::deque<Sample>> samples_;  // by tag id, oldest first
  int64_t next_sample_ns_ = 0;
  int64_t newest_ns_ = 0;
  bool sampled_ = false;
  DriftReport report_;
};

}  // namespace birdseye::node
