#include "core/vision/corner_refiner.h"

#include "core/util/config_error.h"
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace birdseye::vision {

bool CornerRefinerOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& field, const std::string& range, double value) {
    if (why) *why = "corner refiner " + field + ": expected " + range + ", got " + util::FormatNumber(value);
    return false;
  };
  if (!(min_cell_px > 0)) return fail("min_cell_px", "> 0 px", min_cell_px);
  if (!(max_shift_px > 0)) return fail("max_shift_px", "> 0 px", max_shift_px);
  if (iterations < 1) return fail("iterations", ">= 1", iterations);
  if (!(edge_margin >= 0 && edge_margin < 0.5)) return fail("edge_margin", "[0, 0.5)", edge_margin);
  return true;
}

namespace {

// Bilinear sample with OpenCV's pixel-centre convention; nullopt outside the image.
std::optional<double> Sample(const cv::Mat& g, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= g.cols || y0 + 1 >= g.rows) return std::nullopt;
  const double fx = x - x0, fy = y - y0;
  const uint8_t* r0 = g.ptr<uint8_t>(y0);
  const uint8_t* r1 = g.ptr<uint8_t>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

// Where the profile along `normal` (unit, pointing out of the tag) crosses the mid-level between
// the dark inside and the light outside, as a signed offset from `p`, px.
std::optional<double> EdgeOffset(const cv::Mat& g, const Eigen::Vector2d& p,
                                 const Eigen::Vector2d& normal, double half_width) {
  constexpr double kStep = 0.25;
  const int n = static_cast<int>(std::floor(half_width / kStep));
  if (n < 3) return std::nullopt;
  std::vector<double> v(2 * n + 1);
  for (int i = -n; i <= n; ++i) {
    const Eigen::Vector2d q = p + (i * kStep) * normal;
    const auto s = Sample(g, q.x(), q.y());
    if (!s) return std::nullopt;
    v[i + n] = *s;
  }
  const double inside = (v[0] + v[1] + v[2]) / 3, outside = (v[2 * n] + v[2 * n - 1] + v[2 * n - 2]) / 3;
  if (outside - inside < 20) return std::nullopt;  // too little contrast to place the edge
  const double mid = 0.5 * (inside + outside);
  // The crossing closest to the current estimate.
  std::optional<double> best;
  for (int i = 0; i < 2 * n; ++i) {
    if ((v[i] - mid) * (v[i + 1] - mid) <= 0 && v[i] != v[i + 1]) {
      const double s = (i - n + (mid - v[i]) / (v[i + 1] - v[i])) * kStep;
      if (!best || std::abs(s) < std::abs(*best)) best = s;
    }
  }
  return best;
}

// Total-least-squares line through points: returns (normal, offset) with normal . x = offset.
std::optional<std::pair<Eigen::Vector2d, double>> FitLine(const std::vector<Eigen::Vector2d>& pts) {
  if (pts.size() < 3) return std::nullopt;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const Eigen::Vector2d normal = es.eigenvectors().col(0);
  return std::make_pair(normal, normal.dot(mean));
}

std::optional<Eigen::Vector2d> Intersect(const std::pair<Eigen::Vector2d, double>& a,
                                         const std::pair<Eigen::Vector2d, double>& b) {
  Eigen::Matrix2d m;
  m.row(0) = a.first.transpose();
  m.row(1) = b.first.transpose();
  if (std::abs(m.determinant()) < 1e-12) return std::nullopt;
  return m.inverse() * Eigen::Vector2d(a.second, b.second);
}

std::optional<RefinedCorners> Undistorted(const geometry::CameraModel& camera,
                                          const std::array<Eigen::Vector2d, 4>& pixels) {
  RefinedCorners out;
  for (int k = 0; k < 4; ++k) {
    const auto n = camera.Undistort(pixels[k]);
    if (!n) return std::nullopt;
    out.normalized[k] = *n;
    out.pixels[k] = pixels[k];
  }
  return out;
}

}  // namespace

std::optional<RefinedCorners> RefineCorners(const cv::Mat& gray, const geometry::CameraModel& camera,
                                            const TagDetection& detection,
                                            const CornerRefinerOptions& options) {
  auto base = Undistorted(camera, detection.corners);
  if (!base || !options.enabled || gray.empty()) return base;
  double min_edge = 1e9;
  for (int k = 0; k < 4; ++k) {
    min_edge = std::min(min_edge, (detection.corners[(k + 1) % 4] - detection.corners[k]).norm());
  }
  const double cell_px = min_edge / TagBlackCells();
  if (cell_px < options.min_cell_px) return base;
  const double half_width = std::min(0.8 * cell_px, 3.0);

  std::array<Eigen::Vector2d, 4> pixels = detection.corners;
  RefinedCorners current = *base;
  for (int it = 0; it < options.iterations; ++it) {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const auto& p : pixels) centre += p / 4;
    std::array<std::pair<Eigen::Vector2d, double>, 4> lines;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d a = pixels[k], b = pixels[(k + 1) % 4];
      const double length = (b - a).norm();
      Eigen::Vector2d normal(-(b - a).y() / length, (b - a).x() / length);
      if (normal.dot((a + b) / 2 - centre) < 0) normal = -normal;
      const int samples = std::clamp(static_cast<int>(length / 4.0), 6, 30);
      std::vector<Eigen::Vector2d> edge_points;
      Eigen::Vector2d previous = current.normalized[k];
      for (int s = 0; s < samples; ++s) {
        const double t = options.edge_margin + (1 - 2 * options.edge_margin) * (s + 0.5) / samples;
        const Eigen::Vector2d p = a + t * (b - a);
        const auto offset = EdgeOffset(gray, p, normal, half_width);
        if (!offset) continue;
        const auto n = camera.Undistort(p + *offset * normal, &previous);
        if (n) {
          edge_points.push_back(*n);
          previous = *n;
        }
      }
      const auto line = FitLine(edge_points);
      if (!line || edge_points.size() < static_cast<size_t>(samples / 2)) return base;
      lines[k] = *line;
    }
    RefinedCorners next;
    next.refined = true;
    for (int k = 0; k < 4; ++k) {
      // Corner k joins edge k-1 (from corner k-1) and edge k (to corner k+1).
      const auto c = Intersect(lines[(k + 3) % 4], lines[k]);
      if (!c) return base;
      next.normalized[k] = *c;
      next.pixels[k] = camera.Distort(*c);
      if ((next.pixels[k] - detection.corners[k]).norm() > options.max_shift_px) return base;
    }
    current = next;
    pixels = next.pixels;
  }
  return current;
}

}  // namespace birdseye::vision
