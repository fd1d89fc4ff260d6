#pragma once
// Zone registration: the camera's full pose in the polygon frame from every visible floor and
// landmark tag corner. Tag-level RANSAC over single-tag IPPE hypotheses, then Levenberg-Marquardt
// on the inliers' corners in raw pixels through the full lens model.
#include <optional>
#include <string>
#include <vector>

#include "core/field/field_layout.h"
#include "core/vision/corner_refiner.h"
#include "core/vision/zone.h"

namespace birdseye::vision {

struct RegistrationOptions {
  double inlier_px = 2.0;  // a tag is an inlier when its RMS corner reprojection is below, px
  int min_tags = 1;        // fewest inlier tags accepted
  // False with *why naming the field (inlier_px > 0, min_tags >= 1) when out of range.
  bool Check(std::string* why = nullptr) const;
};

// One known tag as seen on the frame.
struct ObservedTag {
  int id = 0;
  RefinedCorners corners;
};

struct TagResidual {
  int id = 0;
  double rms_px = 0;  // corner reprojection, px
  double rms_mm = 0;  // detected corner rays cut with the tag's plane vs surveyed corners, mm
  bool inlier = false;
};

struct Registration {
  geometry::Isometry3 polygon_from_camera;
  std::vector<TagResidual> tags;  // every known tag observed, sorted by id
  double rms_px = 0;              // over inliers
  double rms_mm = 0;
  std::optional<Eigen::Matrix3d> polygon_from_image;  // published-method homography
};

// Estimates the camera pose. Observed tags not in the layout are ignored. nullopt with *why set
// when fewer than min_tags tags agree.
std::optional<Registration> RegisterCamera(const geometry::CameraModel& camera,
                                           const field::FieldLayout& layout,
                                           const std::vector<ObservedTag>& observed,
                                           const RegistrationOptions& options, std::string* why);

// Both IPPE solutions (camera_from_polygon, 0 to 2) of one planar tag from its four corners in
// the polygon frame and their normalized image points, libapriltag's order. Pure.
std::vector<geometry::Isometry3> SingleTagPoses(const std::array<Eigen::Vector3d, 4>& corners_in_polygon,
                                                const RefinedCorners& seen);

// `zone` with its pose, floor homography, inlier tags and residuals from `registration`, and the
// calibration id recomputed (name and camera unchanged).
Zone WithRegistration(Zone zone, const Registration& registration);

// t with a small update d on the left: rotation vector d[0..2] turns it, d[3..5] is added to its
// translation (m). The parameterisation of RefinePose and of the lens refinement. Pure.
geometry::Isometry3 PerturbPose(const geometry::Isometry3& t, const Eigen::Matrix<double, 6, 1>& d);

// Camera pose from 3D points and their raw pixels by Levenberg-Marquardt from `initial`
// (camera_from_points). Exposed for tests and intrinsics work.
geometry::Isometry3 RefinePose(const geometry::CameraModel& camera,
                               const std::vector<Eigen::Vector3d>& points,
                               const std::vector<Eigen::Vector2d>& pixels,
                               const geometry::Isometry3& initial);

}  // namespace birdseye::vision
