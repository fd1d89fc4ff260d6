#pragma once
// Lane metrics (the published system's future work, and a class's driving exercise): per robot
// and lane, the time inside the lane (|lateral offset| <= width / 2), the signed lateral offset
// while inside (+ left of the lane's direction), average speed and path length.
#include <string>
#include <vector>

#include "core/field/field_layout.h"
#include "eval/selfloc.h"
#include "core/geometry/trajectory.h"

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

}  // namespace birdseye::eval
