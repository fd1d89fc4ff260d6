#pragma once
// Sub-pixel tag corners that hold under lens distortion, without undistorting the image.
//
// libapriltag fits straight lines to the quad's edges in the raw image, where a distorted lens
// bends them, and its corners carry that bias. The refiner samples each edge of the black square
// on the raw frame (the mid-level crossing of the intensity profile across the edge, by bilinear
// interpolation), undistorts only those edge points, fits one straight line per edge in
// normalized coordinates, and intersects neighbouring lines.
#include <array>
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/geometry/camera_model.h"
#include "core/vision/tag_detector.h"

namespace birdseye::vision {

struct CornerRefinerOptions {
  bool enabled = true;          // false: corners are libapriltag's, only undistorted
  double min_cell_px = 2.5;     // skip refinement for tags whose cells are smaller, px
  double max_shift_px = 2.0;    // reject a refinement that moves a corner further, px
  int iterations = 1;           // resample along the refined edges this many times
  double edge_margin = 0.12;    // leave this fraction of each edge at both ends unsampled

  // True when in range; otherwise false with *why naming the field and its range.
  bool Check(std::string* why = nullptr) const;
};

// Corners of one tag: normalized (undistorted x/z, y/z) and the same points distorted back to
// raw pixels, libapriltag's order.
struct RefinedCorners {
  std::array<Eigen::Vector2d, 4> normalized;
  std::array<Eigen::Vector2d, 4> pixels;
  bool refined = false;  // false: libapriltag's corners, undistorted only
};

// Pure function of its inputs; thread-safe. nullopt when the corners cannot be undistorted.
std::optional<RefinedCorners> RefineCorners(const cv::Mat& gray, const geometry::CameraModel& camera,
                                            const TagDetection& detection,
                                            const CornerRefinerOptions& options);

}  // namespace birdseye::vision
