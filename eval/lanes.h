#pragma once
// Lane metrics (the published system's future work, and a class's driving exercise): per robot
// and lane, the time inside the lane (|lateral offset| <= width / 2), the signed lateral offset
// while inside (+ left of the lane's direction), average speed and path length; and a drive's
// deviation from a reference path, in turns and overall.
#include <string>
#include <vector>

#include "core/field/field_layout.h"
#include "core/geometry/trajectory.h"
#include "eval/selfloc.h"

namespace birdseye::eval {

struct LaneResult {
  std::string robot, lane;
  double duration_s = 0;       // time the trajectory covers, s
  double inside_s = 0;         // time inside this lane, s
  Stats offset_m;              // signed lateral offset while inside (rmse, mean, std, min, max), m
  double max_abs_offset_m = 0; // while inside
  double path_length_m = 0;
  double average_speed = 0;    // m/s over the whole trajectory
};

LaneResult EvaluateLane(const std::string& robot, const std::vector<Pose2>& trajectory, const field::Lane& lane);

std::string LanesMarkdown(const std::vector<LaneResult>& results);
std::string LanesCsv(const std::vector<LaneResult>& results);

// Deviation from a reference path (a lane's centre, or a reference drive given as a trajectory):
// the distance of each trajectory pose from the path, over the whole drive and over the turns
// only (poses whose nearest path point lies where the path's heading turns faster than
// turn_curvature, rad/m).
struct PathResult {
  std::string robot, reference;
  Stats deviation_m;       // all poses
  Stats turn_deviation_m;  // poses in turns
  size_t turn_poses = 0;
};
// Options of the reference-path comparison.
struct PathOptions {
  double turn_curvature = 0.5;  // reference path turns faster than this are turns, rad/m
  // False with *why naming the option (--turn-curvature > 0).
  bool Check(std::string* why) const;
};
PathResult EvaluatePath(const std::string& robot, const std::vector<Pose2>& trajectory, const std::string& reference_name,
                        const std::vector<Eigen::Vector2d>& reference, double turn_curvature = 0.5);
std::string PathsMarkdown(const std::vector<PathResult>& results);
std::string PathsCsv(const std::vector<PathResult>& results);

}  // namespace birdseye::eval
