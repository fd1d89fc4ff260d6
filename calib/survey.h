#pragma once
// The floor survey: every floor tag's position and yaw on the planar floor (z = 0) and every
// camera's full pose, solved jointly from the cameras' views of the floor tags, with a few
// hand-surveyed tags (anchors) held fixed and optional tape-measured distances between tags.
//
// Start: the anchors are placed; then, best connected camera first (a walk over the camera-tag
// graph), each camera is posed from the placed tags it sees (single-tag IPPE hypotheses, the one
// that makes all of its tags lie as squares on the floor wins) and places the tags it sees by
// cutting their corner rays with the floor. Then Levenberg-Marquardt over all unknowns on the
// corners in raw pixels through the full lens model, Huber loss. Uncertainty from (J^T W J)^-1
// scaled by the residual variance. Pure (no files, no network, no clock); thread-compatible.
#include <optional>
#include <string>
#include <vector>

#include "core/field/field_layout.h"
#include "core/geometry/camera_model.h"
#include "core/geometry/pose.h"
#include "core/vision/corner_refiner.h"
#include "core/vision/registration.h"
#include "core/vision/tag_detector.h"

namespace birdseye::calib {

// One fixed camera and what it saw.
struct SurveyCamera {
  std::string name;                // the zone's name, for the report
  geometry::CameraModel camera;    // intrinsics (the zone or camera file's)
  // The zone file's pose, when there is one: only compared with the solved pose, never used.
  std::optional<geometry::Isometry3> polygon_from_camera_hint;
  // Refined corners of the floor tags seen (raw px and normalized), one list per frame; the
  // camera does not move between frames. Ids that are not floor tags of the layout are ignored.
  std::vector<std::vector<vision::ObservedTag>> frames;
};

// A measured distance between two floor tags' centres.
struct TagDistance {
  int a = 0, b = 0;      // tag ids
  double metres = 0;     // centre to centre, m
  double sigma_m = 0.001;  // its 1-sigma, m
};

struct SurveyOptions {
  std::vector<int> anchors;       // tags held fixed (hand-surveyed); empty: every surveyed floor tag
  double huber_px = 0.2;          // corner residual beyond which the loss grows linearly, px (about
                                  // twice the refined corners' noise: blurred, noisy tags bias a few)
  double corner_sigma_px = 0.2;   // corner noise a distance residual is weighed against, px
  double flag_min_mm = 5;         // a hand-surveyed tag is flagged when off by more than this, mm
  double flag_sigmas = 4;         // ... and by more than this many of its sigma
  int max_iterations = 200;       // Levenberg-Marquardt iterations per solve
  // False with *why naming the field (as birdseye-calib survey's flag where there is one) and its
  // range.
  bool Check(std::string* why) const;
};

enum class TagStatus {
  kAnchor,    // held fixed at its hand-surveyed position
  kSolved,    // solved from the views (a hand-surveyed one agreed)
  kFlagged,   // hand-surveyed, but the views put it elsewhere: a typo in the survey?
  kUnsolved,  // no camera connected to an anchor saw it
};
// "anchor", "solved", "FLAGGED", "unsolved".
std::string ToString(TagStatus status);

struct SurveyedTag {
  int id = 0;
  TagStatus status = TagStatus::kUnsolved;
  field::FloorTag tag;           // solved (or, unsolved, as given); sigma_mm and anchor filled
  bool hand_surveyed = false;    // the input gave its position
  // Solved minus hand-surveyed centre distance, mm (hand-surveyed tags; anchors by leaving each
  // out in turn when there are >= 3, else 0); and the sigma it was judged against, mm.
  double disagreement_mm = 0;
  double disagreement_sigma_mm = 0;
  bool compared = false;         // disagreement_mm was measured
  std::vector<std::string> cameras;  // names of the cameras that saw it
};

struct SurveyedCamera {
  std::string name;
  bool connected = false;        // a chain of shared tags leads to an anchor; else nothing solved
  geometry::Isometry3 polygon_from_camera = geometry::Isometry3::Identity();
  double rms_px = 0;             // corner reprojection over its observations, px
  double sigma_mm = 0;           // 1-sigma of the camera centre (radial, 3D), mm
  double sigma_deg = 0;          // 1-sigma of its orientation, degrees
  int tags_seen = 0;             // distinct floor tags it saw
  std::optional<double> hint_shift_mm;  // solved centre minus the hint's, mm
};

// Cameras tied together by shared tags, and the final anchors they see.
struct CameraGroup {
  std::vector<std::string> cameras;
  std::vector<int> anchors;  // ids; one anchor alone holds the group by that tag's yaw only
};

struct SurveyResult {
  std::vector<SurveyedTag> tags;         // every floor tag of the layout, in layout order
  std::vector<SurveyedCamera> cameras;   // in input order
  field::FieldLayout layout;             // the input with every solved tag's position, sigma, anchor
  std::vector<int> anchors;              // the anchors the final solve held fixed
  std::vector<int> never_seen;           // floor tags no camera saw
  std::vector<std::string> unconnected;  // cameras no chain of shared tags ties to an anchor
  std::vector<CameraGroup> groups;       // cameras sharing tags, in order of their first camera
  double rms_px = 0;                     // over every corner of the connected cameras, px
  int corners = 0;                       // corner observations used
  int iterations = 0;                    // of the final solve
};

// The floor tags of the layout (surveyed or not) that `detector` finds on gray (a raw frame of
// the camera's size), their corners refined as birdseye-calib zone refines them; other tags and
// corners that cannot be refined are left out.
std::vector<vision::ObservedTag> ObserveFloorTags(const cv::Mat& gray, const geometry::CameraModel& camera,
                                                  const field::FieldLayout& layout, const vision::TagDetector& detector,
                                                  const vision::CornerRefinerOptions& refiner);

// Solves the survey. The layout may hold unsurveyed floor tags (field::Unsurveyed::kAllow).
// nullopt with *why for options out of range, anchors that are not surveyed floor tags, fewer than
// 2 anchors, distances naming unknown tags, or no camera connected to an anchor.
std::optional<SurveyResult> SurveyFloor(const field::FieldLayout& layout, const std::vector<SurveyCamera>& cameras,
                                        const std::vector<TagDistance>& distances, const SurveyOptions& options,
                                        std::string* why);

}  // namespace birdseye::calib
