#include "viewer/map_view.h"

#include <algorithm>

namespace birdseye::viewer {

MapView MapView::Fit(double width_m, double length_m, double left, double top, double vw, double vh, double margin_px) {
  MapView m;
  width_m = std::max(width_m, 0.1);
  length_m = std::max(length_m, 0.1);
  m.px_per_m = std::max(1.0, std::min((vw - 2 * margin_px) / width_m, (vh - 2 * margin_px) / length_m));
  m.origin_u = left + (vw - m.px_per_m * width_m) / 2;
  m.origin_v = top + vh - (vh - m.px_per_m * length_m) / 2;
  return m;
}

void MapView::ZoomAt(double u, double v, double factor) {
  const Eigen::Vector2d p = PolygonFromScreen(u, v);
  px_per_m = std::clamp(px_per_m * factor, 1.0, 100000.0);
  origin_u = u - px_per_m * p.x();
  origin_v = v + px_per_m * p.y();
}

void MapView::CentreOn(double x, double y, double centre_u, double centre_v) {
  origin_u = centre_u - px_per_m * x;
  origin_v = centre_v + px_per_m * y;
}

}  // namespace birdseye::viewer
