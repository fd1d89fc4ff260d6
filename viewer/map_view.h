#pragma once
// The map's screen transform: polygon metres to window pixels (x right, y up on the floor; y
// down on the screen). Pure value type, so drawing, picking and tests share one definition.
#include <Eigen/Core>

namespace birdseye::viewer {

struct MapView {
  double px_per_m = 100;   // zoom, screen px per polygon m
  double origin_u = 0;     // screen position of the polygon origin, px
  double origin_v = 0;

  Eigen::Vector2d ScreenFromPolygon(double x, double y) const { return {origin_u + px_per_m * x, origin_v - px_per_m * y}; }
  Eigen::Vector2d PolygonFromScreen(double u, double v) const { return {(u - origin_u) / px_per_m, (origin_v - v) / px_per_m}; }

  // Fits a polygon of width x length metres into a viewport (left, top, width, height px) with a
  // margin, centred.
  static MapView Fit(double width_m, double length_m, double left, double top, double vw, double vh, double margin_px = 30);
  // Zooms by factor about a screen point (that point stays put).
  void ZoomAt(double u, double v, double factor);
  void Pan(double du, double dv) {
    origin_u += du;
    origin_v += dv;
  }
  // Centres a polygon point in the viewport (follow mode).
  void CentreOn(double x, double y, double centre_u, double centre_v);
};

}  // namespace birdseye::viewer
