#include "core/vision/registration.h"

#include "core/util/config_error.h"
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

namespace birdseye::vision {

bool RegistrationOptions::Check(std::string* why) const {
  if (!(inlier_px > 0)) {
    if (why) *why = "registration inlier_px: expected > 0 px, got " + util::FormatNumber(inlier_px);
    return false;
  }
  if (min_tags < 1) {
    if (why) *why = "registration min_tags: expected >= 1, got " + std::to_string(min_tags);
    return false;
  }
  return true;
}

geometry::Isometry3 PerturbPose(const geometry::Isometry3& t, const Eigen::Matrix<double, 6, 1>& d) {
  geometry::Isometry3 out = t;
  const Eigen::Vector3d w = d.head<3>();
  if (w.norm() > 0) out.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * t.linear();
  out.translation() = t.translation() + d.tail<3>();
  return out;
}

namespace {

using geometry::Isometry3;

Isometry3 Perturb(const Isometry3& t, const Eigen::Matrix<double, 6, 1>& d) { return PerturbPose(t, d); }

Eigen::VectorXd Residuals(const geometry::CameraModel& camera, const std::vector<Eigen::Vector3d>& pts,
                          const std::vector<Eigen::Vector2d>& px, const Isometry3& camera_from_points) {
  Eigen::VectorXd r(2 * pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto p = camera.Project(camera_from_points * pts[i]);
    const Eigen::Vector2d e = p ? Eigen::Vector2d(*p - px[i]) : Eigen::Vector2d(1e3, 1e3);
    r.segment<2>(2 * i) = e;
  }
  return r;
}

double TagRmsPx(const geometry::CameraModel& camera, const std::array<Eigen::Vector3d, 4>& corners,
                const RefinedCorners& seen, const Isometry3& camera_from_polygon) {
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    const auto p = camera.Project(camera_from_polygon * corners[k]);
    if (!p) return 1e9;
    sum += (*p - seen.pixels[k]).squaredNorm();
  }
  return std::sqrt(sum / 4);
}

double TagRmsMm(const std::array<Eigen::Vector3d, 4>& corners, const RefinedCorners& seen,
                const Isometry3& polygon_from_camera) {
  const Eigen::Vector3d normal = (corners[1] - corners[0]).cross(corners[3] - corners[0]).normalized();
  const Eigen::Vector3d origin = polygon_from_camera.translation();
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d dir = polygon_from_camera.linear() * Eigen::Vector3d(seen.normalized[k].x(), seen.normalized[k].y(), 1);
    const double denom = normal.dot(dir);
    if (std::abs(denom) < 1e-12) return 1e9;
    const double s = normal.dot(corners[0] - origin) / denom;
    sum += (origin + s * dir - corners[k]).squaredNorm();
  }
  return 1000 * std::sqrt(sum / 4);
}

}  // namespace

std::vector<Isometry3> SingleTagPoses(const std::array<Eigen::Vector3d, 4>& corners, const RefinedCorners& seen) {
  // IPPE wants the tag's own frame: express corners relative to the tag plane.
  const Eigen::Vector3d o = corners[0];
  const Eigen::Vector3d ex = (corners[1] - o).normalized();
  const Eigen::Vector3d ez = ex.cross(corners[3] - o).normalized();
  const Eigen::Vector3d ey = ez.cross(ex);
  Eigen::Matrix3d polygon_from_plane_r;
  polygon_from_plane_r << ex, ey, ez;
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d q = polygon_from_plane_r.transpose() * (corners[c] - o);
    obj.emplace_back(q.x(), q.y(), 0);
    img.emplace_back(seen.normalized[c].x(), seen.normalized[c].y());
  }
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::solvePnPGeneric(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvecs, tvecs, false, cv::SOLVEPNP_IPPE);
  } catch (const cv::Exception&) {
    return {};
  }
  Isometry3 plane_in_polygon = Isometry3::Identity();
  plane_in_polygon.linear() = polygon_from_plane_r;
  plane_in_polygon.translation() = o;
  std::vector<Isometry3> out;
  for (size_t s = 0; s < rvecs.size(); ++s) {
    const Isometry3 camera_from_plane = geometry::FromRvecTvec(cv::Vec3d(rvecs[s]), cv::Vec3d(tvecs[s]));
    out.push_back(camera_from_plane * plane_in_polygon.inverse());
  }
  return out;
}

Isometry3 RefinePose(const geometry::CameraModel& camera, const std::vector<Eigen::Vector3d>& pts,
                     const std::vector<Eigen::Vector2d>& px, const Isometry3& initial) {
  Isometry3 t = initial;
  Eigen::VectorXd r = Residuals(camera, pts, px, t);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  for (int it = 0; it < 100; ++it) {
    Eigen::MatrixXd j(r.size(), 6);
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      const double h = 1e-7;
      d[k] = h;
      j.col(k) = (Residuals(camera, pts, px, Perturb(t, d)) - Residuals(camera, pts, px, Perturb(t, -d))) / (2 * h);
    }
    const Eigen::MatrixXd jtj = j.transpose() * j;
    const Eigen::VectorXd jtr = j.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() *= 1 + lambda;
      const Eigen::Matrix<double, 6, 1> step = -a.ldlt().solve(jtr);
      const Isometry3 candidate = Perturb(t, step);
      const Eigen::VectorXd rc = Residuals(camera, pts, px, candidate);
      if (rc.squaredNorm() < cost) {
        const double gain = cost - rc.squaredNorm();
        t = candidate;
        r = rc;
        cost = rc.squaredNorm();
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (gain < 1e-14 * (1 + cost) || step.norm() < 1e-13) return t;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return t;
}

Zone WithRegistration(Zone zone, const Registration& registration) {
  zone.polygon_from_camera = registration.polygon_from_camera;
  zone.polygon_from_image = registration.polygon_from_image;
  zone.tags_used.clear();
  for (const auto& t : registration.tags) {
    if (t.inlier) zone.tags_used.push_back(t.id);
  }
  zone.residual_px = registration.rms_px;
  zone.residual_mm = registration.rms_mm;
  zone.calibration_id = CalibrationId(zone);
  return zone;
}

std::optional<Registration> RegisterCamera(const geometry::CameraModel& camera,
                                           const field::FieldLayout& layout,
                                           const std::vector<ObservedTag>& observed,
                                           const RegistrationOptions& options, std::string* why) {
  struct Known {
    const ObservedTag* seen;
    std::array<Eigen::Vector3d, 4> corners;
  };
  std::vector<Known> known;
  for (const auto& o : observed) {
    if (const auto c = layout.KnownTagCorners(o.id)) known.push_back({&o, *c});
  }
  if (known.empty()) {
    if (why) *why = "no floor or landmark tag of the field layout is visible";
    return std::nullopt;
  }
  // Hypotheses: IPPE on each tag's own 4 corners (both solutions), in normalized coordinates.
  std::vector<Isometry3> hypotheses;
  for (const auto& k : known) {
    for (const auto& h : SingleTagPoses(k.corners, k.seen->corners)) hypotheses.push_back(h);
  }
  if (hypotheses.empty()) {
    if (why) *why = "no pose hypothesis could be formed from the visible tags";
    return std::nullopt;
  }
  // Each hypothesis is refined on the tags that agree with it, loosely then tightly; the one
  // with the most inlier tags, then the lowest residual, wins. Refining every hypothesis (not
  // only the best-scoring start) resolves the two-fold IPPE ambiguity of small, distant tags.
  auto inlier_points = [&](const Isometry3& pose, double threshold, std::vector<Eigen::Vector3d>* pts,
                           std::vector<Eigen::Vector2d>* px) {
    pts->clear();
    px->clear();
    for (const auto& k : known) {
      if (TagRmsPx(camera, k.corners, k.seen->corners, pose) >= threshold) continue;
      for (int c = 0; c < 4; ++c) {
        pts->push_back(k.corners[c]);
        px->push_back(k.seen->corners.pixels[c]);
      }
    }
  };
  std::optional<Isometry3> best;
  size_t best_inliers = 0;
  double best_cost = 1e18;
  for (const auto& start : hypotheses) {
   // Gated from the start, and also from a fit to every visible tag (which finds the joint
   // pose when single-tag starts each explain only their own tag).
   for (const double first : {4 * options.inlier_px, 1e12}) {
    Isometry3 pose = start;
    std::vector<Eigen::Vector3d> pts;
    std::vector<Eigen::Vector2d> px;
    for (double threshold : {first, 4 * options.inlier_px, options.inlier_px}) {
      inlier_points(pose, threshold, &pts, &px);
      if (pts.empty()) break;
      pose = RefinePose(camera, pts, px, pose);
    }
    inlier_points(pose, options.inlier_px, &pts, &px);
    if (pts.empty()) continue;
    const double cost = Residuals(camera, pts, px, pose).squaredNorm() / pts.size();
    if (pts.size() > best_inliers || (pts.size() == best_inliers && cost < best_cost)) {
      best = pose;
      best_inliers = pts.size();
      best_cost = cost;
    }
   }
  }
  if (!best) {
    if (why) *why = "no pose agrees with any visible tag within " + std::to_string(options.inlier_px) + " px";
    return std::nullopt;
  }
  const Isometry3 camera_from_polygon = *best;
  Registration reg;
  reg.polygon_from_camera = camera_from_polygon.inverse();
  int inliers = 0;
  double sum_px = 0, sum_mm = 0;
  std::vector<cv::Point2d> h_img, h_floor;
  for (const auto& k : known) {
    TagResidual r;
    r.id = k.seen->id;
    r.rms_px = TagRmsPx(camera, k.corners, k.seen->corners, camera_from_polygon);
    r.rms_mm = TagRmsMm(k.corners, k.seen->corners, reg.polygon_from_camera);
    r.inlier = r.rms_px < options.inlier_px;
    if (r.inlier) {
      ++inliers;
      sum_px += r.rms_px * r.rms_px;
      sum_mm += r.rms_mm * r.rms_mm;
    }
    reg.tags.push_back(r);
    // The published method: one homography from the floor tags' lower-left corners only.
    for (const auto& f : layout.floor_tags) {
      if (f.id == r.id && r.inlier) {
        const auto& n = k.seen->corners.normalized[0];
        h_img.emplace_back(camera.fx * n.x() + camera.cx, camera.fy * n.y() + camera.cy);
        h_floor.emplace_back(f.x, f.y);
      }
    }
  }
  std::sort(reg.tags.begin(), reg.tags.end(), [](const TagResidual& a, const TagResidual& b) { return a.id < b.id; });
  if (inliers < options.min_tags) {
    if (why) *why = "only " + std::to_string(inliers) + " tags agree on a pose (need " + std::to_string(options.min_tags) + ")";
    return std::nullopt;
  }
  reg.rms_px = std::sqrt(sum_px / inliers);
  reg.rms_mm = std::sqrt(sum_mm / inliers);
  if (h_img.size() >= 4) {
    const cv::Mat h = cv::findHomography(h_img, h_floor, 0);
    if (!h.empty()) {
      Eigen::Matrix3d hm;
      for (int i = 0; i < 9; ++i) hm(i / 3, i % 3) = h.at<double>(i / 3, i % 3);
      reg.polygon_from_image = hm;
    }
  }
  return reg;
}

}  // namespace birdseye::vision
