#pragma once
// The field layout: the polygon, its surveyed floor tags, landmark tags off the floor, and the
// robots with their tags. All lengths metres, angles radians, in the polygon frame (origin at the
// polygon's lower-left corner, x right, y up seen from above, z up).
//
// Tag frame (every tag): origin at the centre of the black square, x from its left edge to its
// right edge as printed, y from bottom to top as printed, z out of the printed face. Tag size is
// the edge of the black square.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/geometry/pose.h"

namespace birdseye::field {

// A tag lying flat on the floor, printed face up.
struct FloorTag {
  int id = 0;
  double size = 0;  // black square edge, m
  double x = 0;     // lower-left corner of the black square (as printed, upright), m
  double y = 0;
  double yaw = 0;   // tag x axis against polygon +x, counter-clockwise, rad
  bool surveyed = true;  // false: x, y, yaw unknown yet (birdseye-calib survey solves them)
  bool anchor = false;   // held fixed by the survey that wrote this file
  double sigma_mm = 0;   // the survey's 1-sigma position uncertainty, mm (0: hand-surveyed or anchor)

  geometry::Isometry3 PolygonFromTag() const;
};

// A tag anywhere (wall, post) with a surveyed full pose.
struct LandmarkTag {
  int id = 0;
  double size = 0;  // m
  geometry::Isometry3 polygon_from_tag = geometry::Isometry3::Identity();
};

// A robot carrying one tag on top, face up, its plane `height` above the floor.
struct Robot {
  std::string name;
  int tag = 0;
  double size = 0;        // tag's black square edge, m
  double height = 0;      // tag plane above the floor, m
  double yaw_offset = 0;  // robot heading = tag yaw + yaw_offset, rad
  double radius = 0;      // footprint radius for contact and drawing, m (0: unknown)
};

// A driving lane: its centre polyline and width, m.
struct Lane {
  std::string name;
  double width = 0;
  std::vector<Eigen::Vector2d> centre;  // at least 2 points
};

// A named area of the floor: a closed polygon, m.
struct Region {
  std::string name;
  std::vector<Eigen::Vector2d> outline;  // at least 3 points
};

// A named line segment on the floor (a finish line, a gate): crossing it is an event, m.
struct Line {
  std::string name;
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
};

// A picture of the floor drawn under the map: the image's lower-left corner at (x, y) and its
// width in metres (height from the aspect ratio).
struct Background {
  std::string image;  // path, relative to the field file's folder unless absolute
  double x = 0, y = 0, width = 0;
};

struct FieldLayout {
  std::string tag_family = "tag36h11";
  double width = 0;   // polygon extent along x, m (0: unknown)
  double length = 0;  // polygon extent along y, m (0: unknown)
  std::vector<FloorTag> floor_tags;
  std::vector<LandmarkTag> landmarks;
  std::vector<Robot> robots;
  std::vector<Lane> lanes;
  std::vector<Region> regions;
  std::vector<Line> lines;
  Background background;  // image empty: none

  // The robot carrying tag id, or nullptr.
  const Robot* FindRobot(int tag) const;
  // The four corners of a floor or landmark tag in the polygon frame, in libapriltag's order
  // (bottom-left, bottom-right, top-right, top-left as printed); nullopt for other ids and for
  // floor tags that are not surveyed.
  std::optional<std::array<Eigen::Vector3d, 4>> KnownTagCorners(int id) const;
};

// Corners of a tag of edge `size` in its own frame, libapriltag's order.
std::array<Eigen::Vector3d, 4> TagCornersInTag(double size);

// Whether a layout may hold floor tags written `surveyed: false` (position still unknown).
enum class Unsurveyed {
  kRefuse,  // everything that tracks or registers: every floor tag needs its position
  kAllow,   // birdseye-calib survey, which solves them
};

// The ranges LoadFieldLayout accepts (every number must also be finite).
inline constexpr int kTagIds = 587;                // tag36h11 ids are 0..586 (floor, landmark, robot tags)
inline constexpr double kMaxCoordinate = 1000;     // |x|, |y|, |z| of tags, points, polygon extent, lane width, m
inline constexpr double kMaxAngle = 10;            // |yaw|, |yaw_offset|, |roll|, |pitch| (rpy), rad
inline constexpr double kMaxTagSize = 2;           // tag size (black square edge) in (0, 2] m
inline constexpr double kMaxRobotHeight = 5;       // robot tag height above the floor in [0, 5] m
inline constexpr double kMaxRobotRadius = 10;      // robot footprint radius in [0, 10] m
inline constexpr size_t kMaxNameLength = 64;       // robot, lane, region and line names: 1..64 printable characters
inline constexpr size_t kMaxListLength = 10000;    // entries of each list, points of each outline

// Loads and checks a field layout YAML file (see deploy/examples/field.yaml). Throws
// util::ConfigError naming the file and field ("robots[2].height") and the accepted range:
// missing keys, unknown keys (with the nearest known name: "robtos: unknown key, did you mean
// robots?"), numbers that are not finite or out of the ranges above, a tag id outside 0..586
// or listed twice (across floor tags, landmarks and robots), a duplicate robot name, an
// unsupported family, and (with kRefuse) a floor tag written `surveyed: false`, named as
// "floor_tags[3] (id 7)".
FieldLayout LoadFieldLayout(const std::string& path, Unsurveyed unsurveyed = Unsurveyed::kRefuse);

// Writes a layout that LoadFieldLayout reads back unchanged (unsurveyed tags without x, y, yaw;
// anchor, sigma_mm and surveyed only on tags a survey wrote).
void SaveFieldLayout(const std::string& path, const FieldLayout& layout);

}  // namespace birdseye::field
