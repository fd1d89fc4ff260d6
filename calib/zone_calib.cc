#include "calib/zone_calib.h"
#include "core/util/config_error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace birdseye::calib {

bool ZoneCalibOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (name.empty()) return fail("zone name must not be empty");
  return detector.Check(why) && refiner.Check(why) && registration.Check(why) && lens.Check(why);
}

FrameObservation ObserveFrame(const geometry::CameraModel& camera, const field::FieldLayout& layout, const cv::Mat& gray,
                              const ZoneCalibOptions& options) {
  const vision::TagDetector detector(options.detector);
  FrameObservation frame;
  for (const auto& d : detector.Detect(gray)) {
    if (!layout.KnownTagCorners(d.id)) {
      frame.ignored.push_back(d.id);
      continue;
    }
    const auto corners = vision::RefineCorners(gray, camera, d, options.refiner);
    if (corners) frame.observed.push_back({d.id, *corners});
  }
  return frame;
}

std::vector<vision::ObservedTag> PoolObservations(const std::vector<FrameObservation>& frames, std::map<int, int>* frames_seen,
                                                  double max_spread_px) {
  std::map<int, std::vector<const vision::ObservedTag*>> by_tag;
  for (const auto& frame : frames) {
    for (const auto& o : frame.observed) by_tag[o.id].push_back(&o);
  }
  std::vector<vision::ObservedTag> pooled;
  if (frames_seen) frames_seen->clear();
  for (const auto& [id, seen] : by_tag) {
    // The median corner of each of the 8 coordinates over the frames; with 3 or more frames an
    // observation off it by more than max_spread_px (a tag half covered by a passing foot that
    // still decodes) is left out.
    std::array<double, 8> median{};
    for (int c = 0; c < 8; ++c) {
      std::vector<double> v;
      for (const auto* o : seen) v.push_back(o->corners.pixels[c / 2][c % 2]);
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      median[c] = v[v.size() / 2];
    }
    auto typical = [&](const vision::ObservedTag& o) {
      if (seen.size() < 3) return true;
      for (int c = 0; c < 8; ++c) {
        if (std::abs(o.corners.pixels[c / 2][c % 2] - median[c]) > max_spread_px) return false;
      }
      return true;
    };
    vision::ObservedTag t;
    t.id = id;
    t.corners.refined = true;
    t.corners.normalized.fill(Eigen::Vector2d::Zero());
    t.corners.pixels.fill(Eigen::Vector2d::Zero());
    int n = 0;
    for (const auto* o : seen) {
      if (!typical(*o)) continue;
      ++n;
      t.corners.refined = t.corners.refined && o->corners.refined;
      for (int k = 0; k < 4; ++k) {
        t.corners.normalized[k] += o->corners.normalized[k];
        t.corners.pixels[k] += o->corners.pixels[k];
      }
    }
    for (int k = 0; k < 4; ++k) {
      t.corners.normalized[k] /= n;
      t.corners.pixels[k] /= n;
    }
    pooled.push_back(t);
    if (frames_seen) (*frames_seen)[id] = static_cast<int>(seen.size());
  }
  return pooled;
}

UnseenTags NeverSeen(const vision::Zone& zone, const field::FieldLayout& layout, const std::vector<int>& seen) {
  std::vector<int> surveyed;
  for (const auto& t : layout.floor_tags) surveyed.push_back(t.id);
  for (const auto& t : layout.landmarks) surveyed.push_back(t.id);
  std::sort(surveyed.begin(), surveyed.end());
  const auto camera_from_polygon = zone.polygon_from_camera.inverse();
  const auto& cam = zone.camera;
  UnseenTags unseen;
  for (int id : surveyed) {
    if (std::find(seen.begin(), seen.end(), id) != seen.end()) continue;
    const auto known = layout.KnownTagCorners(id);
    if (!known) continue;  // not surveyed (yet): nothing to say where it is
    const auto& corners = *known;
    const Eigen::Vector3d centre = (corners[0] + corners[1] + corners[2] + corners[3]) / 4;
    const Eigen::Vector3d in_camera = camera_from_polygon * centre;
    const auto p = in_camera.z() > 0 ? cam.Project(in_camera) : std::nullopt;
    const bool inside = p && p->x() >= 0 && p->y() >= 0 && p->x() < cam.width && p->y() < cam.height;
    (inside ? unseen.in_view : unseen.out_of_view).push_back(id);
  }
  return unseen;
}

namespace {

// The inlier tags of a registration (every known tag observed when all_observed) with their
// surveyed corners and pixels, sorted by id.
std::vector<vision::TagCorrespondence> InlierCorners(const field::FieldLayout& layout, const std::vector<vision::ObservedTag>& observed,
                                                     const vision::Registration& registration, bool all_observed = false) {
  std::vector<vision::TagCorrespondence> tags;
  for (const auto& o : observed) {
    const auto known = layout.KnownTagCorners(o.id);
    const bool inlier = all_observed || std::any_of(registration.tags.begin(), registration.tags.end(),
                                                    [&](const vision::TagResidual& t) { return t.id == o.id && t.inlier; });
    if (!known || !inlier) continue;
    vision::TagCorrespondence t;
    t.id = o.id;
    t.corners = *known;
    t.pixels = o.corners.pixels;
    tags.push_back(t);
  }
  return tags;
}

// Decides on the lens refinement (options.refine_lens, the held-out rule) from the observed
// tags and the pose fitted with the given lens, and fills *report; the joint fit when it is to
// be applied.
std::optional<vision::PoseLensFit> DecideLens(const geometry::CameraModel& camera, std::vector<vision::TagCorrespondence> tags,
                                              const vision::PoseLensFit& pose_only, const ZoneCalibOptions& options, LensReport* report) {
  using Mode = ZoneCalibOptions::RefineLens;
  if (options.refine_lens == Mode::kOff) {
    report->reason = "lens refinement off: the camera file's lens kept";
    return std::nullopt;
  }
  // Tags the given lens calls outliers may be the ones at the edges that lens gets wrong: the
  // lens is fitted to every observed tag, then the tags still off by inlier_px under the fitted
  // lens are dropped and it is fitted again, until none is.
  for (int round = 0; round < 5 && static_cast<int>(tags.size()) >= options.lens.min_tags; ++round) {
    const vision::PoseLensFit trial = vision::FitPoseAndLens(camera, tags, pose_only.camera_from_polygon, options.lens, true);
    std::vector<vision::TagCorrespondence> keep;
    for (const auto& t : tags) {
      if (vision::TagReprojectionPx(trial.camera, trial.camera_from_polygon, t, nullptr) < options.registration.inlier_px) keep.push_back(t);
    }
    if (keep.size() == tags.size()) break;
    tags = keep;
  }
  if (static_cast<int>(tags.size()) < options.lens.min_tags) {
    report->reason = "lens not refined: " + std::to_string(tags.size()) + " inlier tags, a refinement needs " +
                     std::to_string(options.lens.min_tags) + " (to hold some out)";
    return std::nullopt;
  }
  report->tried = true;
  report->held_out = vision::HeldOut(camera, tags, pose_only.camera_from_polygon, options.lens);
  const vision::PoseLensFit joint = vision::FitPoseAndLens(camera, tags, pose_only.camera_from_polygon, options.lens, true);
  const auto names = vision::IntrinsicNames(camera);
  const Eigen::VectorXd before = (Eigen::VectorXd(4) << camera.fx, camera.fy, camera.cx, camera.cy).finished();
  for (size_t k = 0; k < joint.free.size(); ++k) {
    const int i = joint.free[k];
    LensReport::Parameter p;
    p.name = names[i];
    auto value = [i](const geometry::CameraModel& c) {
      return i == 0 ? c.fx : i == 1 ? c.fy : i == 2 ? c.cx : i == 3 ? c.cy : c.distortion[i - 4];
    };
    p.before = value(camera);
    p.after = value(joint.camera);
    p.prior_sigma = i < 2 ? options.lens.focal_sigma * before[i] : i < 4 ? options.lens.centre_sigma_px : options.lens.distortion_sigma;
    p.posterior_sigma = std::sqrt(std::max(0.0, joint.covariance(6 + k, 6 + k)));
    report->parameters.push_back(p);
  }
  const auto& h = report->held_out;
  const bool gains = h.refined_px < (1 - options.lens.min_gain) * h.prior_px;
  char line[200];
  std::snprintf(line, sizeof(line), "held-out RMS %.4f px -> %.4f px (needs below %.4f px, %.0f%% less)", h.prior_px, h.refined_px,
                (1 - options.lens.min_gain) * h.prior_px, 100 * options.lens.min_gain);
  if (options.refine_lens == Mode::kOn) {
    report->reason = std::string("lens refined (--refine-lens on); ") + line;
  } else {
    report->reason = std::string(gains ? "lens refined: " : "lens kept (the floor does not predict unseen tags better): ") + line;
    if (!gains) return std::nullopt;
  }
  return joint;
}

}  // namespace

std::optional<ZoneCalibResult> CalibrateZoneFromFrames(const geometry::CameraModel& camera, const field::FieldLayout& layout,
                                                       const std::vector<FrameObservation>& frames, const ZoneCalibOptions& options,
                                                       std::string* why) {
  if (!options.Check(why)) return std::nullopt;
  if (frames.empty()) {
    if (why) *why = "no frames";
    return std::nullopt;
  }
  ZoneCalibResult result;
  result.frames = static_cast<int>(frames.size());
  result.observed = PoolObservations(frames, &result.frames_seen);
  for (const auto& f : frames) result.ignored.insert(result.ignored.end(), f.ignored.begin(), f.ignored.end());
  std::sort(result.ignored.begin(), result.ignored.end());
  result.ignored.erase(std::unique(result.ignored.begin(), result.ignored.end()), result.ignored.end());
  const auto reg = vision::RegisterCamera(camera, layout, result.observed, options.registration, why);
  if (!reg) return std::nullopt;
  result.registration = *reg;
  vision::Zone base;
  base.name = options.name;
  base.camera = camera;
  const auto tags = InlierCorners(layout, result.observed, *reg);
  vision::PoseLensFit fit = vision::FitPoseAndLens(camera, tags, reg->polygon_from_camera.inverse(), options.lens, false);
  if (const auto joint = DecideLens(camera, InlierCorners(layout, result.observed, *reg, true), fit, options, &result.lens)) {
    // The tags' normalized corners under the refined lens, registered again with it.
    std::vector<vision::ObservedTag> observed = result.observed;
    for (auto& o : observed) {
      for (int k = 0; k < 4; ++k) {
        if (const auto n = joint->camera.Undistort(o.corners.pixels[k])) o.corners.normalized[k] = *n;
      }
    }
    std::string again;
    if (const auto refined = vision::RegisterCamera(joint->camera, layout, observed, options.registration, &again)) {
      result.lens.applied = true;
      result.observed = observed;
      result.registration = *refined;
      base.camera = joint->camera;
      fit = *joint;
    } else {
      result.lens.reason = "lens kept: the registration with the refined lens failed: " + again;
    }
  }
  result.zone = vision::WithRegistration(base, result.registration);
  result.floor_sigma = vision::PropagateToFloor(fit);
  result.zone.floor_sigma_mm = result.floor_sigma.centre_mm;
  result.zone.floor_sigma_worst_mm = result.floor_sigma.worst_mm;
  const auto& z = result.zone;
  std::vector<int> seen;
  for (const auto& o : result.observed) seen.push_back(o.id);
  result.unseen = NeverSeen(z, layout, seen);
  return result;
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
  return CalibrateZoneFromFrames(camera, layout, {ObserveFrame(camera, layout, gray, options)}, options, why);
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
