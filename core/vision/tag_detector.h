#pragma once
// A move-only RAII wrapper over libapriltag's detector (tag36h11). The C headers stay in the .cc.
#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace birdseye::vision {

struct TagDetectorOptions {
  double decimate = 1.0;         // quad_decimate: quad search on an image this many times smaller
  int threads = 1;               // worker threads inside libapriltag
  double blur_sigma = 0.0;       // quad_sigma: Gaussian blur before segmentation, px (0: none)
  bool refine_edges = true;      // snap quad edges to gradients (only matters when decimate > 1)
  double decode_sharpening = 0.25;
  int max_hamming = 1;           // bits corrected while decoding (0..2); also the accept threshold
  double min_decision_margin = 20.0;  // reject weaker decodes (libapriltag's units, 0..255)
  int min_cluster_pixels = 5;    // qtp.min_cluster_pixels

  // True when every field is in range; otherwise false with *why naming the node's flag
  // (--decimate 1..16, --threads 1..64, --blur 0..10 px, --max-hamming 0..2, --min-margin 0..255).
  bool Check(std::string* why = nullptr) const;
};

// libapriltag's pixel coordinates minus this are OpenCV's (libapriltag: pixel centres at +0.5).
inline constexpr double kLibapriltagPixelShift = 0.5;

// One decoded tag on a raw (distorted) frame. Pixels in OpenCV's convention: the centre of the
// top-left pixel is (0, 0).
struct TagDetection {
  int id = 0;
  int hamming = 0;
  float decision_margin = 0;
  // libapriltag's order: bottom-left, bottom-right, top-right, top-left of the upright tag.
  std::array<Eigen::Vector2d, 4> corners;
  Eigen::Vector2d center;
};

// Not thread-safe: one detector per thread. Move-only.
class TagDetector {
 public:
  // Aborts on options that fail Check(): callers check them at start-up.
  explicit TagDetector(const TagDetectorOptions& options = {});
  ~TagDetector();
  TagDetector(TagDetector&&) noexcept;
  TagDetector& operator=(TagDetector&&) noexcept;
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  // Detects tags on an 8-bit single-channel image (continuous or not). Output sorted by id, then
  // by centre x. Detections over max_hamming or under min_decision_margin are dropped.
  std::vector<TagDetection> Detect(const cv::Mat& gray) const;

  const TagDetectorOptions& options() const { return options_; }

 private:
  struct Impl;
  TagDetectorOptions options_;
  std::unique_ptr<Impl> impl_;
};

// The tag's black-and-white cell pattern, (total_width x total_width) = 10 x 10 cells for
// tag36h11, row 0 at the top as printed: 0 black, 255 white. The black square is cells 1..8.
cv::Mat TagPattern(int id);
// Number of cells across the black square (8 for tag36h11).
int TagBlackCells();

}  // namespace birdseye::vision
