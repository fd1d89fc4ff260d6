#include "calib/zone_calib.h"
#include "core/util/config_error.h"

#include <opencv2/imgproc.hpp>

namespace birdseye::calib {

bool ZoneCalibOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (name.empty()) return fail("zone name must not be empty");
  return detector.Check(why) && refiner.Check(why) && registration.Check(why);
}

std::optional<ZoneCalibResult> CalibrateZone(const geometry::CameraModel& camera, const field::FieldLayout& layout,
                                             const cv::Mat& gray, const ZoneCalibOptions& options, std::string* why) {
  if (!options.Check(why)) return std::nullopt;
  if (gray.cols != camera.width || gray.rows != camera.height) {
    if (why) {
      *why = "image is " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) + " but the camera is calibrated for " +
             std::to_string(camera.width) + "x" + std::to_string(camera.height);
    }
    return std::nullopt;
  }
  const vision::TagDetector detector(options.detector);
  ZoneCalibResult result;
  for (const auto& d : detector.Detect(gray)) {
    if (!layout.KnownTagCorners(d.id)) {
      result.ignored.push_back(d.id);
      continue;
    }
    const auto corners = vision::RefineCorners(gray, camera, d, options.refiner);
    if (corners) result.observed.push_back({d.id, *corners});
  }
  const auto reg = vision::RegisterCamera(camera, layout, result.observed, options.registration, why);
  if (!reg) return std::nullopt;
  result.registration = *reg;
  auto& z = result.zone;
  z.name = options.name;
  z.camera = camera;
  z.polygon_from_camera = reg->polygon_from_camera;
  z.polygon_from_image = reg->polygon_from_image;
  for (const auto& t : reg->tags) {
    if (t.inlier) z.tags_used.push_back(t.id);
  }
  z.residual_px = reg->rms_px;
  z.residual_mm = reg->rms_mm;
  z.calibration_id = vision::CalibrationId(z);
  return result;
}

cv::Mat DrawOverlay(const cv::Mat& gray, const field::FieldLayout& layout, const ZoneCalibResult& result) {
  cv::Mat out;
  cv::cvtColor(gray, out, cv::COLOR_GRAY2BGR);
  const auto camera_from_polygon = result.zone.polygon_from_camera.inverse();
  const auto& cam = result.zone.camera;
  auto project = [&](const Eigen::Vector3d& p) -> std::optional<cv::Point2d> {
    const auto q = cam.Project(camera_from_polygon * p);
    if (!q) return std::nullopt;
    return cv::Point2d(q->x(), q->y());
  };
  // The polygon's metre grid on the floor.
  const double w = layout.width > 0 ? layout.width : 10, l = layout.length > 0 ? layout.length : 10;
  for (double x = 0; x <= w + 1e-9; x += 0.5) {
    for (double y = 0; y < l; y += 0.05) {
      const auto a = project({x, y, 0}), b = project({x, std::min(y + 0.05, l), 0});
      if (a && b) cv::line(out, *a, *b, cv::Scalar(200, 160, 0), 1, cv::LINE_AA);
    }
  }
  for (double y = 0; y <= l + 1e-9; y += 0.5) {
    for (double x = 0; x < w; x += 0.05) {
      const auto a = project({x, y, 0}), b = project({std::min(x + 0.05, w), y, 0});
      if (a && b) cv::line(out, *a, *b, cv::Scalar(200, 160, 0), 1, cv::LINE_AA);
    }
  }
  for (const auto& t : result.registration.tags) {
    const auto corners = *layout.KnownTagCorners(t.id);
    std::vector<cv::Point> poly;
    for (const auto& c : corners) {
      if (const auto p = project(c)) poly.emplace_back(cvRound(p->x), cvRound(p->y));
    }
    if (poly.size() == 4) cv::polylines(out, poly, true, t.inlier ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 140, 255), 2, cv::LINE_AA);
    char text[64];
    std::snprintf(text, sizeof(text), "%d: %.2fpx %.1fmm", t.id, t.rms_px, t.rms_mm);
    if (!poly.empty()) cv::putText(out, text, poly[3] + cv::Point(0, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  }
  for (const auto& o : result.observed) {
    for (const auto& p : o.corners.pixels) cv::circle(out, cv::Point2d(p.x(), p.y()), 3, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  char text[128];
  std::snprintf(text, sizeof(text), "%s: %zu tags, RMS %.3f px, %.2f mm", result.zone.name.c_str(), result.zone.tags_used.size(),
                result.zone.residual_px, result.zone.residual_mm);
  cv::putText(out, text, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 255, 255), 2, cv::LINE_AA);
  return out;
}

}  // namespace birdseye::calib
