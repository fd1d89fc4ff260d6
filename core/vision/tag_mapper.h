#pragma once
// Robot tags to polygon poses. The default cuts each corner's ray with the horizontal plane at
// the robot's tag height. The published method (one floor homography from the floor tags'
// lower-left corners, tag height ignored) is kept as a selectable mode for comparison.
#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "core/vision/zone.h"

namespace birdseye::vision {

enum class MappingMode { kRayPlane, kFloorHomography };
std::string ToString(MappingMode mode);                       // "ray" or "homography"
std::optional<MappingMode> ParseMappingMode(const std::string& name);

struct MapperOptions {
  MappingMode mode = MappingMode::kRayPlane;
  double corner_sigma_px = 0.1;  // assumed noise of each corner coordinate, px (for covariance)
  // False with *why naming --corner-sigma (0..10 px) when out of range.
  bool Check(std::string* why = nullptr) const;
};

// A robot tag's pose in the polygon frame.
struct TagPose {
  double x = 0, y = 0;  // tag centre projected onto the floor, m
  double yaw = 0;       // tag x axis, counter-clockwise from polygon +x, rad
  Eigen::Matrix2d cov_xy = Eigen::Matrix2d::Zero();  // m^2
  double yaw_var = 0;                                 // rad^2
  double height = 0;                                  // tag plane used, m
  std::array<Eigen::Vector3d, 4> corners_in_polygon;  // m
};

// Maps one robot tag's normalized corners (libapriltag's order). nullopt when a ray misses the
// plane or the zone has no homography in kFloorHomography mode. Thread-safe.
std::optional<TagPose> MapRobotTag(const Zone& zone, const std::array<Eigen::Vector2d, 4>& normalized,
                                   double height, const MapperOptions& options);

// Centre and yaw of a square from its 4 corners (libapriltag's order) in a plane.
void SquarePose(const std::array<Eigen::Vector3d, 4>& corners, double* x, double* y, double* yaw);

}  // namespace birdseye::vision
