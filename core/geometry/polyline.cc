#include "core/geometry/polyline.h"

#include <algorithm>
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

}  // namespace birdseye::geometry
