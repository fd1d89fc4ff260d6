#include "core/vision/lens_refinement.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "core/util/config_error.h"
#include "core/vision/registration.h"

namespace birdseye::vision {

bool LensRefinementOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(focal_sigma >= 0 && focal_sigma <= 1)) return fail("lens focal_sigma: expected [0, 1] (fraction of f), got " + util::FormatNumber(focal_sigma));
  if (!(centre_sigma_px >= 0 && centre_sigma_px <= 1e4)) {
    return fail("lens centre_sigma_px: expected [0, 10000] px, got " + util::FormatNumber(centre_sigma_px));
  }
  if (!(distortion_sigma >= 0 && distortion_sigma <= 1e3)) {
    return fail("lens distortion_sigma: expected [0, 1000], got " + util::FormatNumber(distortion_sigma));
  }
  if (!(corner_sigma_px > 0 && corner_sigma_px <= 100)) {
    return fail("lens corner_sigma_px: expected (0, 100] px, got " + util::FormatNumber(corner_sigma_px));
  }
  if (folds < 2 || folds > 20) return fail("lens folds: expected [2, 20], got " + std::to_string(folds));
  if (min_tags < 3 || min_tags > 1000) return fail("lens min_tags: expected [3, 1000], got " + std::to_string(min_tags));
  if (!(min_gain >= 0 && min_gain < 1)) return fail("lens min_gain: expected [0, 1), got " + util::FormatNumber(min_gain));
  return true;
}

namespace {

using geometry::CameraModel;
using geometry::Isometry3;
using Vector6 = Eigen::Matrix<double, 6, 1>;

Eigen::VectorXd Intrinsics(const CameraModel& c) {
  Eigen::VectorXd v(4 + c.distortion.size());
  v.head<4>() << c.fx, c.fy, c.cx, c.cy;
  for (size_t i = 0; i < c.distortion.size(); ++i) v[4 + i] = c.distortion[i];
  return v;
}

CameraModel WithIntrinsics(CameraModel c, const Eigen::VectorXd& v) {
  c.fx = v[0];
  c.fy = v[1];
  c.cx = v[2];
  c.cy = v[3];
  for (size_t i = 0; i < c.distortion.size(); ++i) c.distortion[i] = v[4 + i];
  return c;
}

// The prior's 1 sigma of intrinsic i (0: held fixed).
double PriorSigma(const CameraModel& prior, int i, const LensRefinementOptions& o) {
  if (i < 2) return o.focal_sigma * (i == 0 ? prior.fx : prior.fy);
  if (i < 4) return o.centre_sigma_px;
  return o.distortion_sigma;
}

// The state of the fit: the pose and the full intrinsic vector.
struct State {
  Isometry3 camera_from_polygon;
  Eigen::VectorXd intrinsics;
};

State Apply(const State& s, const std::vector<int>& free, const Eigen::VectorXd& step) {
  State out = s;
  out.camera_from_polygon = PerturbPose(s.camera_from_polygon, step.head<6>());
  for (size_t k = 0; k < free.size(); ++k) out.intrinsics[free[k]] += step[6 + k];
  return out;
}

// Corner residuals in px, then (when weighted) each freed intrinsic's distance from the prior in
// units of corner_sigma_px / its sigma, so that the whole vector is in corner px.
Eigen::VectorXd Residuals(const CameraModel& prior, const std::vector<TagCorrespondence>& tags, const State& s,
                          const std::vector<int>& free, const std::vector<double>& prior_weight) {
  const CameraModel camera = WithIntrinsics(prior, s.intrinsics);
  Eigen::VectorXd r(8 * tags.size() + free.size());
  int row = 0;
  for (const auto& t : tags) {
    for (int c = 0; c < 4; ++c) {
      const auto p = camera.Project(s.camera_from_polygon * t.corners[c]);
      const Eigen::Vector2d e = p ? Eigen::Vector2d(*p - t.pixels[c]) : Eigen::Vector2d(1e3, 1e3);
      r.segment<2>(row) = e;
      row += 2;
    }
  }
  const Eigen::VectorXd p0 = Intrinsics(prior);
  for (size_t k = 0; k < free.size(); ++k) r[row++] = prior_weight[k] * (s.intrinsics[free[k]] - p0[free[k]]);
  return r;
}

Eigen::MatrixXd Jacobian(const CameraModel& prior, const std::vector<TagCorrespondence>& tags, const State& s,
                         const std::vector<int>& free, const std::vector<double>& prior_weight) {
  const int n = 6 + static_cast<int>(free.size());
  Eigen::MatrixXd j(8 * tags.size() + free.size(), n);
  for (int k = 0; k < n; ++k) {
    const double h = k < 6 ? 1e-7 : (free[k - 6] < 4 ? 1e-6 * std::max(1.0, std::abs(s.intrinsics[free[k - 6]])) : 1e-7);
    Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
    d[k] = h;
    j.col(k) = (Residuals(prior, tags, Apply(s, free, d), free, prior_weight) -
                Residuals(prior, tags, Apply(s, free, -d), free, prior_weight)) /
               (2 * h);
  }
  return j;
}

}  // namespace

std::vector<std::string> IntrinsicNames(const CameraModel& camera) {
  std::vector<std::string> names = {"fx", "fy", "cx", "cy"};
  static const char* const kPinhole[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  for (size_t i = 0; i < camera.distortion.size(); ++i) {
    names.push_back(camera.model == geometry::LensModel::kFisheye ? "k" + std::to_string(i + 1) : std::string(kPinhole[std::min<size_t>(i, 7)]));
  }
  return names;
}

PoseLensFit FitPoseAndLens(const CameraModel& prior, const std::vector<TagCorrespondence>& tags,
                           const Isometry3& initial, const LensRefinementOptions& options, bool refine_lens) {
  std::vector<int> free;
  std::vector<double> weight;
  const int m = 4 + static_cast<int>(prior.distortion.size());
  if (refine_lens) {
    for (int i = 0; i < m; ++i) {
      const double sigma = PriorSigma(prior, i, options);
      if (sigma > 0) {
        free.push_back(i);
        weight.push_back(options.corner_sigma_px / sigma);
      }
    }
  }
  State s{initial, Intrinsics(prior)};
  Eigen::VectorXd r = Residuals(prior, tags, s, free, weight);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  for (int it = 0; it < 100; ++it) {
    const Eigen::MatrixXd j = Jacobian(prior, tags, s, free, weight);
    const Eigen::MatrixXd jtj = j.transpose() * j;
    const Eigen::VectorXd jtr = j.transpose() * r;
    bool improved = false, converged = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() *= 1 + lambda;
      a.diagonal().array() += 1e-12;
      const Eigen::VectorXd step = -a.ldlt().solve(jtr);
      const State candidate = Apply(s, free, step);
      const Eigen::VectorXd rc = Residuals(prior, tags, candidate, free, weight);
      if (rc.squaredNorm() < cost) {
        const double gain = cost - rc.squaredNorm();
        s = candidate;
        r = rc;
        cost = rc.squaredNorm();
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        converged = gain < 1e-14 * (1 + cost) || step.norm() < 1e-13;
      } else {
        lambda *= 10;
      }
    }
    if (!improved || converged) break;
  }
  PoseLensFit fit;
  fit.camera = WithIntrinsics(prior, s.intrinsics);
  fit.camera_from_polygon = s.camera_from_polygon;
  fit.free = free;
  const int corners = 4 * static_cast<int>(tags.size());
  const Eigen::VectorXd corner_r = r.head(2 * corners);
  fit.rms_px = std::sqrt(corner_r.squaredNorm() / corners);
  const int n = 6 + static_cast<int>(free.size());
  // Prior-held intrinsics take no degree of freedom from the corners only in part; counting
  // every parameter keeps the noise estimate on the safe side.
  fit.sigma_px = std::sqrt(corner_r.squaredNorm() / std::max(1, 2 * corners - n));
  const Eigen::MatrixXd j = Jacobian(prior, tags, s, free, weight);
  const Eigen::MatrixXd jd = j.topRows(2 * corners);
  Eigen::MatrixXd info = jd.transpose() * jd / std::max(fit.sigma_px * fit.sigma_px, 1e-12);
  for (size_t k = 0; k < free.size(); ++k) {
    const double sigma = PriorSigma(prior, free[k], options);
    info(6 + k, 6 + k) += 1 / (sigma * sigma);
  }
  fit.covariance = info.ldlt().solve(Eigen::MatrixXd::Identity(n, n));
  return fit;
}

double TagReprojectionPx(const CameraModel& camera, const Isometry3& camera_from_polygon, const TagCorrespondence& tag,
                         double* rms_mm) {
  const Isometry3 polygon_from_camera = camera_from_polygon.inverse();
  const Eigen::Vector3d normal = (tag.corners[1] - tag.corners[0]).cross(tag.corners[3] - tag.corners[0]).normalized();
  const Eigen::Vector3d origin = polygon_from_camera.translation();
  double px = 0, mm = 0;
  for (int c = 0; c < 4; ++c) {
    const auto p = camera.Project(camera_from_polygon * tag.corners[c]);
    px += p ? (*p - tag.pixels[c]).squaredNorm() : 1e6;
    const auto n = camera.Undistort(tag.pixels[c]);
    double miss = 1;  // m: a corner that cannot be undistorted counts as a metre off
    if (n) {
      const Eigen::Vector3d dir = polygon_from_camera.linear() * Eigen::Vector3d(n->x(), n->y(), 1);
      const double denom = normal.dot(dir);
      if (std::abs(denom) > 1e-12) miss = (origin + normal.dot(tag.corners[0] - origin) / denom * dir - tag.corners[c]).norm();
    }
    mm += miss * miss;
  }
  if (rms_mm) *rms_mm = 1000 * std::sqrt(mm / 4);
  return std::sqrt(px / 4);
}

HeldOutScores HeldOut(const CameraModel& prior, const std::vector<TagCorrespondence>& tags, const Isometry3& initial,
                      const LensRefinementOptions& options) {
  HeldOutScores s;
  const int folds = std::min<int>(options.folds, static_cast<int>(tags.size()));
  double sum[4] = {0, 0, 0, 0};
  for (int f = 0; f < folds; ++f) {
    std::vector<TagCorrespondence> train, test;
    for (size_t i = 0; i < tags.size(); ++i) (static_cast<int>(i % folds) == f ? test : train).push_back(tags[i]);
    if (train.empty() || test.empty()) continue;
    const PoseLensFit pose_only = FitPoseAndLens(prior, train, initial, options, false);
    const PoseLensFit joint = FitPoseAndLens(prior, train, pose_only.camera_from_polygon, options, true);
    for (const auto& t : test) {
      double mm = 0;
      const double px = TagReprojectionPx(pose_only.camera, pose_only.camera_from_polygon, t, &mm);
      sum[0] += px * px;
      sum[1] += mm * mm;
      const double rpx = TagReprojectionPx(joint.camera, joint.camera_from_polygon, t, &mm);
      sum[2] += rpx * rpx;
      sum[3] += mm * mm;
      ++s.tags;
    }
  }
  if (s.tags > 0) {
    s.prior_px = std::sqrt(sum[0] / s.tags);
    s.prior_mm = std::sqrt(sum[1] / s.tags);
    s.refined_px = std::sqrt(sum[2] / s.tags);
    s.refined_mm = std::sqrt(sum[3] / s.tags);
  }
  return s;
}

bool FloorAtPixel(const CameraModel& camera, const Isometry3& camera_from_polygon, const Eigen::Vector2d& pixel,
                  Eigen::Vector2d* floor) {
  const auto n = camera.Undistort(pixel);
  if (!n) return false;
  const Isometry3 polygon_from_camera = camera_from_polygon.inverse();
  const Eigen::Vector3d origin = polygon_from_camera.translation();
  const Eigen::Vector3d dir = polygon_from_camera.linear() * Eigen::Vector3d(n->x(), n->y(), 1);
  if (!(dir.z() < -1e-9)) return false;
  const double s = -origin.z() / dir.z();
  *floor = (origin + s * dir).head<2>();
  return true;
}

FloorSigma PropagateToFloor(const PoseLensFit& fit) {
  const CameraModel& cam = fit.camera;
  const Eigen::VectorXd base = Intrinsics(cam);
  const int n = 6 + static_cast<int>(fit.free.size());
  const Isometry3 polygon_from_camera = fit.camera_from_polygon.inverse();
  const double height = polygon_from_camera.translation().z();
  const Eigen::Vector2d below = polygon_from_camera.translation().head<2>();
  auto floor_at = [&](const Eigen::VectorXd& d, const Eigen::Vector2d& pixel, Eigen::Vector2d* out) {
    Eigen::VectorXd v = base;
    for (size_t k = 0; k < fit.free.size(); ++k) v[fit.free[k]] += d[6 + k];
    return FloorAtPixel(WithIntrinsics(cam, v), PerturbPose(fit.camera_from_polygon, d.head<6>()), pixel, out);
  };
  auto sigma_mm = [&](const Eigen::Vector2d& pixel) {
    Eigen::Matrix<double, 2, Eigen::Dynamic> j(2, n);
    for (int k = 0; k < n; ++k) {
      const double h = k < 6 ? 1e-7 : (fit.free[k - 6] < 4 ? 1e-4 : 1e-7);
      Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
      d[k] = h;
      Eigen::Vector2d a, b;
      if (!floor_at(d, pixel, &a) || !floor_at(-d, pixel, &b)) return -1.0;
      j.col(k) = (a - b) / (2 * h);
    }
    const Eigen::Matrix2d c = j * fit.covariance * j.transpose();
    return 1000 * std::sqrt(std::max(0.0, c.trace()));
  };
  const Eigen::Vector2d centre((cam.width - 1) / 2.0, (cam.height - 1) / 2.0);
  FloorSigma out;
  out.centre_mm = std::max(0.0, sigma_mm(centre));
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(cam.width - 1, 0),
                                       Eigen::Vector2d(0, cam.height - 1), Eigen::Vector2d(cam.width - 1, cam.height - 1)}) {
    for (double t = 1; t > 0; t -= 0.05) {
      const Eigen::Vector2d pixel = centre + t * (corner - centre);
      Eigen::Vector2d at;
      if (!FloorAtPixel(cam, fit.camera_from_polygon, pixel, &at) || (at - below).norm() > 4 * height) continue;
      const double s = sigma_mm(pixel);
      if (s < 0) continue;
      if (s > out.worst_mm) {
        out.worst_mm = s;
        out.worst_pixel = pixel;
      }
      break;
    }
  }
  if (out.worst_mm < out.centre_mm) {
    out.worst_mm = out.centre_mm;
    out.worst_pixel = centre;
  }
  return out;
}

}  // namespace birdseye::vision
