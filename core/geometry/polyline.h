#pragma once
// Points against polylines (lane centres): nearest point, distance, signed lateral offset (left
// of the direction of travel positive) and arc length along the line. Metres.
#include <vector>

#include <Eigen/Core>

namespace birdseye::geometry {

struct PolylineProjection {
  double distance = 0;        // to the nearest point of the line, m (infinity for an empty line)
  double signed_offset = 0;   // + left of the line's direction, m
  double along = 0;           // arc length from the first point to the nearest point, m
  size_t segment = 0;         // index of the nearest segment's first point
};

PolylineProjection ProjectOntoPolyline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& line);

}  // namespace birdseye::geometry
