#pragma once
// Zone registration from one image of the floor, or from many frames of a live camera: detect
// tags on the raw frames, refine their corners, pool each tag over the frames it was seen in,
// solve the camera's pose in the polygon frame, say which surveyed tags were never seen, and
// draw an overlay for a person to check (surveyed layout reprojected in green, detected corners
// in red).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/field/field_layout.h"
#include "core/vision/corner_refiner.h"
#include "core/vision/lens_refinement.h"
#include "core/vision/registration.h"
#include "core/vision/tag_detector.h"
#include "core/vision/zone.h"

namespace birdseye::calib {

struct ZoneCalibOptions {
  vision::TagDetectorOptions detector;        // libapriltag on the raw frame
  vision::CornerRefinerOptions refiner;       // corners refined on undistorted edges
  vision::RegistrationOptions registration;   // pose solve, inlier threshold in px
  std::string name = "zone";                  // the zone's name in the zone file
  // The lens refined with the pose from the tags' corners: kAuto when the held-out tags say the
  // refined lens predicts them better (held-out RMS px down by more than lens.min_gain), kOn
  // always (given lens.min_tags inlier tags), kOff never.
  enum class RefineLens { kOff, kAuto, kOn } refine_lens = RefineLens::kAuto;
  vision::LensRefinementOptions lens;         // priors (from the given camera), folds, the rule's gain
  // False with *why naming the part out of range (name, detector, refiner, registration, lens).
  bool Check(std::string* why) const;
};

// Surveyed (floor and landmark) tags never observed, split by where the registered pose puts
// their centre: inside the image (hidden by someone, or undetectable) or outside the view.
struct UnseenTags {
  std::vector<int> in_view;      // sorted by id
  std::vector<int> out_of_view;  // sorted by id (also tags behind the camera)
};

// What the lens refinement did: whether it was tried and applied and why, each intrinsic before
// and after with its prior and posterior 1 sigma, the held-out scores with both lenses.
struct LensReport {
  bool tried = false;
  bool applied = false;
  std::string reason;  // one line: the rule's outcome, or why it was not tried
  struct Parameter {
    std::string name;       // fx, fy, cx, cy, k1, ...
    double before = 0, after = 0;  // the given camera's value, the refined one
    double prior_sigma = 0, posterior_sigma = 0;
  };
  std::vector<Parameter> parameters;  // the freed intrinsics, IntrinsicNames order
  vision::HeldOutScores held_out;
};

struct ZoneCalibResult {
  vision::Zone zone;
  vision::Registration registration;
  std::vector<vision::ObservedTag> observed;  // known tags seen (pooled over the frames), sorted by id
  std::vector<int> ignored;                   // tags seen that are not floor/landmark tags, sorted, once each
  int frames = 1;                             // frames pooled
  std::map<int, int> frames_seen;             // per observed tag: frames it was seen in
  UnseenTags unseen;                          // surveyed tags seen in none of the frames
  LensReport lens;                            // the lens refinement (zone.camera is the refined lens when applied)
  vision::FloorSigma floor_sigma;             // also in zone.floor_sigma_mm, floor_sigma_worst_mm
};

// The floor and landmark tags of one frame, detected and refined.
struct FrameObservation {
  std::vector<vision::ObservedTag> observed;  // known tags, detection order
  std::vector<int> ignored;                   // tags seen that are in no floor/landmark list
};

// Detects and refines the known tags of gray (the raw frame, the camera's size; the caller
// checks the size). options must pass Check. Pure; thread-safe.
FrameObservation ObserveFrame(const geometry::CameraModel& camera, const field::FieldLayout& layout, const cv::Mat& gray,
                              const ZoneCalibOptions& options);

// Every tag seen over the frames as one observation: its corners (normalized and raw pixels)
// averaged over the frames it was seen in, refined when every one of them was; sorted by id.
// With 3 or more frames of a tag, a frame whose corners lie further than max_spread_px from the
// tag's median corners (a tag partly covered yet decoded) is left out of its average.
// *frames_seen (when not null) gets each tag's count of frames (those left out included). Pure.
std::vector<vision::ObservedTag> PoolObservations(const std::vector<FrameObservation>& frames,
                                                  std::map<int, int>* frames_seen = nullptr, double max_spread_px = 1.0);

// The surveyed tags of layout that are not in seen, split by where zone's pose projects them.
UnseenTags NeverSeen(const vision::Zone& zone, const field::FieldLayout& layout, const std::vector<int>& seen);

// Registers the camera from the known tags pooled over frames (a tag hidden on some frames
// still counts), refines the lens as options.refine_lens says (camera is the prior), and
// propagates the fit's covariance to the floor. nullopt with *why for options out of range, no frames, or a failed
// registration (too few tags, no inliers).
std::optional<ZoneCalibResult> CalibrateZoneFromFrames(const geometry::CameraModel& camera, const field::FieldLayout& layout,
                                                       const std::vector<FrameObservation>& frames, const ZoneCalibOptions& options,
                                                       std::string* why);

// Registers the camera from the floor and landmark tags it sees in gray (the raw frame, the
// camera's size): CalibrateZoneFromFrames of one frame. nullopt with *why for options out of
// range, an image of another size, or a failed registration (too few tags, no inliers).
std::optional<ZoneCalibResult> CalibrateZone(const geometry::CameraModel& camera, const field::FieldLayout& layout,
                                             const cv::Mat& gray, const ZoneCalibOptions& options, std::string* why);

// A colour overlay of the result on the image.
cv::Mat DrawOverlay(const cv::Mat& gray, const field::FieldLayout& layout, const ZoneCalibResult& result);

}  // namespace birdseye::calib
