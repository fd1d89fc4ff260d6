#include "core/geometry/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace birdseye::geometry {

PolylineProjection ProjectOntoPolyline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& line) {
  PolylineProjection best;
  best.distance = std::numeric_limits<double>::infinity();
  if (line.size() == 1) {
    best.distance = (line[0] - p).norm();
    return best;
  }
  double length = 0;
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d a = line[i], ab = line[i + 1] - a;
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + t * ab;
    const double d = (p - q).norm();
    if (d < best.distance) {
      best.distance = d;
      const double cross = ab.x() * (p - a).y() - ab.y() * (p - a).x();
      best.signed_offset = cross >= 0 ? d : -d;
      best.along = length + t * std::sqrt(l2);
      best.segment = i;
    }
    length += std::sqrt(l2);
  }
  return best;
}

bool InsidePolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const auto& a = polygon[i];
    const auto& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

bool SegmentsCross(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   double* s, int* side) {
  // Sides by the sign of cross(b - a, p - a); a point on the line counts as left, so a step
  // ending on the line and the next leaving it count once, and none is missed to rounding.
  const Eigen::Vector2d e = b - a;
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double c0 = cross(e, p0 - a), c1 = cross(e, p1 - a);
  if ((c0 >= 0) == (c1 >= 0)) return false;
  const double t = c0 / (c0 - c1);  // where the step meets the infinite line
  const Eigen::Vector2d q = p0 + t * (p1 - p0);
  const double u = (q - a).dot(e) / e.squaredNorm();  // where along a-b
  if (u < 0 || u > 1) return false;
  if (s) *s = t;
  if (side) *side = c1 >= 0 ? +1 : -1;
  return true;
}

}  // namespace birdseye::geometry
