#pragma once
// A zone: one camera registered to the polygon frame. The zone file (YAML) is written by
// `birdseye-calib zone` and read by `birdseye-node`.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/geometry/camera_model.h"
#include "core/geometry/pose.h"

namespace birdseye::vision {

struct Zone {
  std::string name = "zone";
  geometry::CameraModel camera;
  // Camera frame (OpenCV: x right, y down, z forward) to polygon frame.
  geometry::Isometry3 polygon_from_camera = geometry::Isometry3::Identity();
  // The published method's floor homography: undistorted pixel (K * normalized, homogeneous)
  // to polygon (x, y, 1). Present when at least 4 floor tags were seen.
  std::optional<Eigen::Matrix3d> polygon_from_image;
  std::vector<int> tags_used;
  double residual_px = 0;  // RMS reprojection residual over the tags used, px
  double residual_mm = 0;  // RMS corner residual on the tags' planes, mm
  // The registration's (and lens refinement's) uncertainty propagated to the floor, 1 sigma of
  // the floor position error's length (sqrt of the 2x2 covariance's trace), at the view's
  // centre and at its worst corner, mm; 0 = unknown. Not part of calibration_id.
  double floor_sigma_mm = 0;
  double floor_sigma_worst_mm = 0;
  std::string calibration_id;  // stable hash of camera and pose; reported by nodes
};

// The ranges LoadZone accepts besides CameraModel::Check's (every number finite).
inline constexpr double kMinCameraHeight = 0.05;       // polygon_from_camera.translation z: the camera above the floor, m
inline constexpr double kMaxCameraCoordinate = 1000;   // |x|, |y|, |z| of the camera, m
// tags_used: ids within field::kTagIds; name, calibration_id: field::kMaxNameLength characters.

// Loads and checks a zone file; throws util::ConfigError naming the file, the field
// ("polygon_from_camera.translation[2]") and the accepted range: unknown keys (with the nearest
// known name), numbers not finite or out of range, a rotation that is not one, a camera
// below kMinCameraHeight, a homography that is not invertible.
Zone LoadZone(const std::string& path);
// The same from a zone file's text (a node's reply, a site file); `source` names it in errors
// (an endpoint, "zones/zone3.yaml").
Zone ParseZone(const std::string& yaml_text, const std::string& source);
// Writes a zone file that LoadZone reads back (every number with full precision).
void SaveZone(const std::string& path, const Zone& zone);
// A short hex digest of the camera model and pose, used as calibration_id.
std::string CalibrationId(const Zone& zone);

}  // namespace birdseye::vision
