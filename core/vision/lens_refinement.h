#pragma once
// The lens refined by the floor: one Levenberg-Marquardt fit of the camera's pose jointly with
// its intrinsics (fx, fy, cx, cy and the distortion coefficients) to known tags' corners, the
// board calibration's camera acting as a Gaussian prior on each intrinsic; its covariance; a
// held-out check (tags split into folds) of whether the refined lens predicts unseen tags better
// than the board's; and the fit's uncertainty propagated to the floor.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/geometry/camera_model.h"
#include "core/geometry/pose.h"

namespace birdseye::vision {

struct LensRefinementOptions {
  double focal_sigma = 0.005;     // prior 1 sigma of fx and fy, fraction of the focal length (0: held fixed)
  double centre_sigma_px = 4;     // prior 1 sigma of cx and cy, px (0: held fixed)
  double distortion_sigma = 1;    // prior 1 sigma of each distortion coefficient (0: held fixed)
  double corner_sigma_px = 0.1;   // corner noise that weighs the corners against the prior, px
  int folds = 20;                 // held-out check: the tags split into this many folds, at most one per tag (2..20)
  int min_tags = 6;               // fewest inlier tags to try a refinement at all
  double min_gain = 0.2;          // refine when the held-out RMS px falls by more than this fraction (0..1)
  // False with *why naming the field and its range.
  bool Check(std::string* why = nullptr) const;
};

// One known tag's corners: surveyed (polygon frame, m) and seen (raw pixels), libapriltag order.
struct TagCorrespondence {
  int id = 0;
  std::array<Eigen::Vector3d, 4> corners;
  std::array<Eigen::Vector2d, 4> pixels;
};

// The names of a camera's intrinsic parameters, in the order the fit uses: fx fy cx cy, then
// the distortion coefficients (k1 k2 p1 p2 k3 ... for pinhole, k1 k2 k3 k4 for fisheye).
std::vector<std::string> IntrinsicNames(const geometry::CameraModel& camera);

struct PoseLensFit {
  geometry::CameraModel camera;               // the prior's camera with the fitted intrinsics
  geometry::Isometry3 camera_from_polygon;
  // Parameters: 6 of the pose (a rotation vector applied on the left of camera_from_polygon,
  // then its translation, m), then the freed intrinsics (indices `free` into IntrinsicNames).
  std::vector<int> free;
  Eigen::MatrixXd covariance;   // of those parameters: (J'J / sigma_px^2 + prior information)^-1
  double sigma_px = 0;          // corner noise estimated from the residuals (dof-corrected), px
  double rms_px = 0;            // RMS corner reprojection, px
};

// Fits the pose (from initial) and, when refine_lens, the intrinsics the options free, to the
// tags. options must pass Check; tags non-empty. Pure; thread-safe.
PoseLensFit FitPoseAndLens(const geometry::CameraModel& prior, const std::vector<TagCorrespondence>& tags,
                           const geometry::Isometry3& initial_camera_from_polygon, const LensRefinementOptions& options,
                           bool refine_lens);

// A tag's RMS corner reprojection (px) and its detected corner rays cut with the tag's plane
// against the surveyed corners (mm, *rms_mm) under a camera and pose. Pure.
double TagReprojectionPx(const geometry::CameraModel& camera, const geometry::Isometry3& camera_from_polygon,
                         const TagCorrespondence& tag, double* rms_mm);

// The held-out check: the tags split into min(options.folds, tags) folds (by position in
// `tags`, tag i in fold i % folds; with the default 20, each tag of a zone of up to 20 is held
// out alone); for each fold, the pose alone (the prior's lens) and the pose with the lens
// are fitted to the other folds and scored on it. RMS over every held-out corner.
struct HeldOutScores {
  int tags = 0;                 // tags held out (all of them, once each)
  double prior_px = 0, prior_mm = 0;      // the prior's lens
  double refined_px = 0, refined_mm = 0;  // the refined lens
};
HeldOutScores HeldOut(const geometry::CameraModel& prior, const std::vector<TagCorrespondence>& tags,
                      const geometry::Isometry3& initial_camera_from_polygon, const LensRefinementOptions& options);

// The fit's uncertainty on the floor (z = 0): the floor point seen at a pixel, its 2x2
// covariance from fit.covariance, and 1 sigma of the position error's length,
// sqrt(trace), mm, at the image centre and the worst of the four image corners (a corner whose
// ray misses the floor, or meets it further than 4 camera heights away, is walked in towards
// the centre).
struct FloorSigma {
  double centre_mm = 0;
  double worst_mm = 0;
  Eigen::Vector2d worst_pixel = Eigen::Vector2d::Zero();  // where worst_mm is, px
};
FloorSigma PropagateToFloor(const PoseLensFit& fit);

// The floor point (polygon x, y, m) seen at pixel under a camera and pose; false when the ray
// misses the floor. Pure.
bool FloorAtPixel(const geometry::CameraModel& camera, const geometry::Isometry3& camera_from_polygon,
                  const Eigen::Vector2d& pixel, Eigen::Vector2d* floor);

}  // namespace birdseye::vision
