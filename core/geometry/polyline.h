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

// True when p lies inside the closed polygon (even-odd rule; points on an edge may go either way).
bool InsidePolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon);

// Whether the step p0 -> p1 crosses the segment a-b: the fraction s along the step (0..1) and
// the side p1 ends on (+1 left of a->b, -1 right). A point on the line counts as left, so a step
// ending exactly on the line and the next one leaving it make one crossing.
bool SegmentsCross(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   double* s, int* side);

}  // namespace birdseye::geometry
