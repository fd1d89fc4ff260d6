#include "core/vision/tag_detector.h"

#include "core/util/config_error.h"
#include <algorithm>
#include <cstdlib>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

namespace birdseye::vision {

bool TagDetectorOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& option, const std::string& range, double value) {
    if (why) *why = option + ": expected " + range + ", got " + util::FormatNumber(value);
    return false;
  };
  if (!(decimate >= 1 && decimate <= 16)) return fail("--decimate", "1..16", decimate);
  if (threads < 1 || threads > 64) return fail("--threads", "1..64", threads);
  if (!(blur_sigma >= 0 && blur_sigma <= 10)) return fail("--blur", "0..10 px", blur_sigma);
  if (max_hamming < 0 || max_hamming > 2) return fail("--max-hamming", "0..2 bits", max_hamming);
  if (!(min_decision_margin >= 0 && min_decision_margin <= 255)) return fail("--min-margin", "0..255", min_decision_margin);
  if (!(decode_sharpening >= 0)) return fail("decode_sharpening", ">= 0", decode_sharpening);
  if (min_cluster_pixels < 0) return fail("min_cluster_pixels", ">= 0", min_cluster_pixels);
  return true;
}

struct TagDetector::Impl {
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
  ~Impl() {
    if (detector) apriltag_detector_destroy(detector);
    if (family) tag36h11_destroy(family);
  }
};

TagDetector::TagDetector(const TagDetectorOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  if (!options.Check()) std::abort();
  impl_->family = tag36h11_create();
  impl_->detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl_->detector, impl_->family, options.max_hamming);
  impl_->detector->quad_decimate = static_cast<float>(options.decimate);
  impl_->detector->quad_sigma = static_cast<float>(options.blur_sigma);
  impl_->detector->nthreads = options.threads;
  impl_->detector->refine_edges = options.refine_edges;
  impl_->detector->decode_sharpening = options.decode_sharpening;
  impl_->detector->qtp.min_cluster_pixels = options.min_cluster_pixels;
}

TagDetector::~TagDetector() = default;
TagDetector::TagDetector(TagDetector&&) noexcept = default;
TagDetector& TagDetector::operator=(TagDetector&&) noexcept = default;

std::vector<TagDetection> TagDetector::Detect(const cv::Mat& gray) const {
  std::vector<TagDetection> out;
  if (gray.empty() || gray.type() != CV_8UC1) return out;
  image_u8_t im{gray.cols, gray.rows, static_cast<int32_t>(gray.step[0]), gray.data};
  zarray_t* detections = apriltag_detector_detect(impl_->detector, &im);
  for (int i = 0; i < zarray_size(detections); ++i) {
    apriltag_detection_t* det;
    zarray_get(detections, i, &det);
    if (det->hamming > options_.max_hamming || det->decision_margin < options_.min_decision_margin) {
      continue;
    }
    TagDetection d;
    d.id = det->id;
    d.hamming = det->hamming;
    d.decision_margin = det->decision_margin;
    // libapriltag puts the centre of pixel (0, 0) at (0.5, 0.5); OpenCV, and birdseye, at
    // (0, 0). sim/renderer_test pins this shift down on exact renderings.
    for (int k = 0; k < 4; ++k) {
      d.corners[k] = Eigen::Vector2d(det->p[k][0] - kLibapriltagPixelShift, det->p[k][1] - kLibapriltagPixelShift);
    }
    d.center = Eigen::Vector2d(det->c[0] - kLibapriltagPixelShift, det->c[1] - kLibapriltagPixelShift);
    out.push_back(d);
  }
  apriltag_detections_destroy(detections);
  std::sort(out.begin(), out.end(), [](const TagDetection& a, const TagDetection& b) {
    return a.id != b.id ? a.id < b.id : a.center.x() < b.center.x();
  });
  return out;
}

cv::Mat TagPattern(int id) {
  apriltag_family_t* family = tag36h11_create();
  cv::Mat pattern;
  if (id >= 0 && id < static_cast<int>(family->ncodes)) {
    image_u8_t* im = apriltag_to_image(family, id);
    pattern = cv::Mat(im->height, im->width, CV_8UC1, im->buf, im->stride).clone();
    image_u8_destroy(im);
  }
  tag36h11_destroy(family);
  return pattern;
}

int TagBlackCells() { return 8; }

}  // namespace birdseye::vision
