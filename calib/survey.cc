#include "calib/survey.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <Eigen/Dense>

#include "core/util/config_error.h"

namespace birdseye::calib {

bool SurveyOptions::Check(std::string* why) const {
  using util::FormatNumber;
  using util::Reject;
  if (!(huber_px > 0)) return Reject(why, "--huber-px: expected > 0 px, got " + FormatNumber(huber_px));
  if (!(corner_sigma_px > 0)) return Reject(why, "survey corner_sigma_px: expected > 0 px, got " + FormatNumber(corner_sigma_px));
  if (!(flag_min_mm >= 0)) return Reject(why, "--flag-mm: expected >= 0 mm, got " + FormatNumber(flag_min_mm));
  if (!(flag_sigmas > 0)) return Reject(why, "survey flag_sigmas: expected > 0, got " + FormatNumber(flag_sigmas));
  if (max_iterations < 1 || max_iterations > 10000) {
    return Reject(why, "survey max_iterations: expected 1..10000, got " + std::to_string(max_iterations));
  }
  return true;
}

std::string ToString(TagStatus s) {
  switch (s) {
    case TagStatus::kAnchor: return "anchor";
    case TagStatus::kSolved: return "solved";
    case TagStatus::kFlagged: return "FLAGGED";
    case TagStatus::kUnsolved: return "unsolved";
  }
  return "?";
}

namespace {

using geometry::Isometry3;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Residual8 = Eigen::Matrix<double, 8, 1>;

// A floor tag's unknowns: its centre's x, y on the floor (m) and its yaw (rad).
Vector3d StateOf(const field::FloorTag& t) {
  const Vector3d c = t.PolygonFromTag().translation();
  return {c.x(), c.y(), t.yaw};
}

field::FloorTag WithState(field::FloorTag t, const Vector3d& s) {
  const double h = t.size / 2, c = std::cos(s[2]), n = std::sin(s[2]);
  t.yaw = geometry::WrapAngle(s[2]);
  t.x = s[0] - (c * h - n * h);
  t.y = s[1] - (n * h + c * h);
  return t;
}

std::array<Vector3d, 4> CornersOf(const Vector3d& s, double size) {
  auto corners = field::TagCornersInTag(size);
  const double c = std::cos(s[2]), n = std::sin(s[2]);
  for (auto& p : corners) p = Vector3d(s[0] + c * p.x() - n * p.y(), s[1] + n * p.x() + c * p.y(), 0);
  return corners;
}

struct Observation {
  int camera = 0;
  int tag = 0;  // index into layout.floor_tags
  const vision::RefinedCorners* seen = nullptr;
};

struct Distance {
  int a = 0, b = 0;  // tag indices
  double metres = 0, sigma_m = 0;
};

struct Problem {
  const field::FieldLayout* layout = nullptr;
  const std::vector<SurveyCamera>* cameras = nullptr;
  std::vector<Observation> obs;
  std::vector<std::vector<int>> obs_of_camera;  // indices into obs
  std::vector<Distance> distances;
  SurveyOptions options;
  double Size(int tag) const { return layout->floor_tags[tag].size; }
  const geometry::CameraModel& Camera(int c) const { return (*cameras)[c].camera; }
};

struct Solution {
  std::vector<bool> camera_active;
  std::vector<Isometry3> polygon_from_camera;
  std::vector<bool> tag_fixed;
  std::vector<bool> tag_placed;  // fixed, or placed by a posed camera
  std::vector<Vector3d> tag_state;
  std::vector<double> tag_sigma_mm, camera_sigma_mm, camera_sigma_deg, camera_rms_px;
  double rms_px = 0;
  int corners = 0;
  int iterations = 0;
};

Residual8 ObsResidual(const geometry::CameraModel& camera, const Isometry3& polygon_from_camera, const Vector3d& state,
                      double size, const vision::RefinedCorners& seen) {
  const Isometry3 camera_from_polygon = polygon_from_camera.inverse();
  const auto corners = CornersOf(state, size);
  Residual8 r;
  for (int k = 0; k < 4; ++k) {
    const auto p = camera.Project(camera_from_polygon * corners[k]);
    r.segment<2>(2 * k) = p ? Vector2d(*p - seen.pixels[k]) : Vector2d(1e3, 1e3);
  }
  return r;
}

// Rotation-vector update on the left, centre moved in the polygon frame.
Isometry3 Perturb(const Isometry3& polygon_from_camera, const Eigen::Matrix<double, 6, 1>& d) {
  Isometry3 out = polygon_from_camera;
  const Vector3d w = d.head<3>();
  if (w.norm() > 0) out.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * out.linear();
  out.translation() += d.tail<3>();
  return out;
}

// The tag whose corner rays from the camera meet the floor at the seen corners.
std::optional<Vector3d> TagFromRays(const Isometry3& polygon_from_camera, const vision::RefinedCorners& seen) {
  std::array<Vector3d, 4> p;
  for (int k = 0; k < 4; ++k) {
    const geometry::Ray ray{polygon_from_camera.translation(),
                            polygon_from_camera.linear() * Vector3d(seen.normalized[k].x(), seen.normalized[k].y(), 1)};
    const auto hit = geometry::IntersectHorizontalPlane(ray, 0);
    if (!hit) return std::nullopt;
    p[k] = *hit;
  }
  const Vector3d centre = (p[0] + p[1] + p[2] + p[3]) / 4;
  const Vector3d x_axis = (p[1] - p[0]) + (p[2] - p[3]);
  return Vector3d(centre.x(), centre.y(), std::atan2(x_axis.y(), x_axis.x()));
}

// Poses camera c from the placed tags it sees: every single-tag IPPE hypothesis, refined on all
// placed tags' corners; the winner also makes the camera's unplaced tags, cut from their rays
// with the floor, reproject as the squares they are (which resolves IPPE's mirror ambiguity).
std::optional<Isometry3> PoseCamera(const Problem& p, const Solution& s, int c) {
  const auto& camera = p.Camera(c);
  std::vector<Vector3d> pts;
  std::vector<Vector2d> px;
  std::vector<Isometry3> hypotheses;
  std::set<int> hypothesised;
  for (int o : p.obs_of_camera[c]) {
    const auto& ob = p.obs[o];
    if (!s.tag_placed[ob.tag]) continue;
    const auto corners = CornersOf(s.tag_state[ob.tag], p.Size(ob.tag));
    for (int k = 0; k < 4; ++k) {
      pts.push_back(corners[k]);
      px.push_back(ob.seen->pixels[k]);
    }
    if (hypothesised.insert(ob.tag).second) {
      for (const auto& h : vision::SingleTagPoses(corners, *ob.seen)) hypotheses.push_back(h);
    }
  }
  std::optional<Isometry3> best;
  double best_score = 1e300;
  for (const auto& h : hypotheses) {
    const Isometry3 camera_from_polygon = vision::RefinePose(camera, pts, px, h);
    const Isometry3 polygon_from_camera = camera_from_polygon.inverse();
    double sum = 0;
    int n = 0;
    for (int o : p.obs_of_camera[c]) {
      const auto& ob = p.obs[o];
      std::optional<Vector3d> state;
      if (s.tag_placed[ob.tag]) {
        state = s.tag_state[ob.tag];
      } else {
        state = TagFromRays(polygon_from_camera, *ob.seen);
      }
      sum += state ? ObsResidual(camera, polygon_from_camera, *state, p.Size(ob.tag), *ob.seen).squaredNorm() : 1e12;
      n += 4;
    }
    const double score = sum / std::max(1, n);
    if (score < best_score) {
      best_score = score;
      best = polygon_from_camera;
    }
  }
  return best;
}

// The start: anchors placed, then the best-connected unposed camera (most placed tags seen)
// posed and its tags placed, until no camera sees a placed tag.
Solution Initialise(const Problem& p, const std::set<int>& fixed) {
  const size_t cams = p.cameras->size(), tags = p.layout->floor_tags.size();
  Solution s;
  s.camera_active.assign(cams, false);
  s.polygon_from_camera.assign(cams, Isometry3::Identity());
  s.tag_fixed.assign(tags, false);
  s.tag_placed.assign(tags, false);
  s.tag_state.assign(tags, Vector3d::Zero());
  for (int t : fixed) {
    s.tag_fixed[t] = s.tag_placed[t] = true;
    s.tag_state[t] = StateOf(p.layout->floor_tags[t]);
  }
  std::vector<bool> tried(cams, false);
  for (;;) {
    int pick = -1;
    size_t most = 0;
    for (size_t c = 0; c < cams; ++c) {
      if (tried[c]) continue;
      std::set<int> placed;
      for (int o : p.obs_of_camera[c]) {
        if (s.tag_placed[p.obs[o].tag]) placed.insert(p.obs[o].tag);
      }
      if (placed.size() > most) {
        most = placed.size();
        pick = static_cast<int>(c);
      }
    }
    if (pick < 0) break;
    tried[pick] = true;
    const auto pose = PoseCamera(p, s, pick);
    if (!pose) continue;
    s.camera_active[pick] = true;
    s.polygon_from_camera[pick] = *pose;
    for (int o : p.obs_of_camera[pick]) {
      const auto& ob = p.obs[o];
      if (s.tag_placed[ob.tag]) continue;
      if (const auto state = TagFromRays(*pose, *ob.seen)) {
        s.tag_placed[ob.tag] = true;
        s.tag_state[ob.tag] = *state;
      }
    }
  }
  return s;
}

// Levenberg-Marquardt over the active cameras' poses and the placed, unfixed tags, on dense
// normal equations (a few cameras and a hundred tags make a few hundred unknowns), Huber loss
// on each corner's pixel residual by reweighting. Fills the uncertainties and residuals.
void Adjust(const Problem& p, Solution* sol) {
  const size_t cams = sol->camera_active.size(), tags = sol->tag_state.size();
  std::vector<int> cam_off(cams, -1), tag_off(tags, -1);
  int n = 0;
  for (size_t c = 0; c < cams; ++c) {
    if (sol->camera_active[c]) {
      cam_off[c] = n;
      n += 6;
    }
  }
  for (size_t t = 0; t < tags; ++t) {
    if (sol->tag_placed[t] && !sol->tag_fixed[t]) {
      tag_off[t] = n;
      n += 3;
    }
  }
  std::vector<int> active;
  for (size_t o = 0; o < p.obs.size(); ++o) {
    if (sol->camera_active[p.obs[o].camera] && sol->tag_placed[p.obs[o].tag]) active.push_back(static_cast<int>(o));
  }
  std::vector<const Distance*> dists;
  for (const auto& d : p.distances) {
    if (sol->tag_placed[d.a] && sol->tag_placed[d.b] && (tag_off[d.a] >= 0 || tag_off[d.b] >= 0)) dists.push_back(&d);
  }
  const double k = p.options.huber_px;
  const double dist_scale = p.options.corner_sigma_px;
  // Robust cost; with h and g, the reweighted normal equations, and *wsq the weighted squares.
  auto evaluate = [&](const Solution& s, Eigen::MatrixXd* h, Eigen::VectorXd* g, double* wsq) {
    double cost = 0, weighted = 0;
    if (h) {
      h->setZero(n, n);
      g->setZero(n);
    }
    for (int o : active) {
      const auto& ob = p.obs[o];
      const auto& camera = p.Camera(ob.camera);
      const double size = p.Size(ob.tag);
      const Residual8 r = ObsResidual(camera, s.polygon_from_camera[ob.camera], s.tag_state[ob.tag], size, *ob.seen);
      Residual8 w;
      for (int c = 0; c < 4; ++c) {
        const double e = r.segment<2>(2 * c).norm();
        const double wc = e <= k ? 1.0 : k / e;
        cost += e <= k ? e * e : 2 * k * e - k * k;
        weighted += wc * e * e;
        w[2 * c] = w[2 * c + 1] = wc;
      }
      if (!h) continue;
      Eigen::Matrix<double, 8, 9> j = Eigen::Matrix<double, 8, 9>::Zero();
      const double step = 1e-7;
      const int co = cam_off[ob.camera], to = tag_off[ob.tag];
      if (co >= 0) {
        for (int q = 0; q < 6; ++q) {
          Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
          d[q] = step;
          const Isometry3& pose = s.polygon_from_camera[ob.camera];
          j.col(q) = (ObsResidual(camera, Perturb(pose, d), s.tag_state[ob.tag], size, *ob.seen) -
                      ObsResidual(camera, Perturb(pose, -d), s.tag_state[ob.tag], size, *ob.seen)) /
                     (2 * step);
        }
      }
      if (to >= 0) {
        for (int q = 0; q < 3; ++q) {
          Vector3d d = Vector3d::Zero();
          d[q] = step;
          const Isometry3& pose = s.polygon_from_camera[ob.camera];
          j.col(6 + q) = (ObsResidual(camera, pose, s.tag_state[ob.tag] + d, size, *ob.seen) -
                          ObsResidual(camera, pose, s.tag_state[ob.tag] - d, size, *ob.seen)) /
                         (2 * step);
        }
      }
      const Eigen::Matrix<double, 8, 9> wj = w.asDiagonal() * j;
      const Eigen::Matrix<double, 9, 9> jtj = j.transpose() * wj;
      const Eigen::Matrix<double, 9, 1> jtr = wj.transpose() * r;
      if (co >= 0) {
        h->block<6, 6>(co, co) += jtj.block<6, 6>(0, 0);
        g->segment<6>(co) += jtr.head<6>();
      }
      if (to >= 0) {
        h->block<3, 3>(to, to) += jtj.block<3, 3>(6, 6);
        g->segment<3>(to) += jtr.tail<3>();
      }
      if (co >= 0 && to >= 0) {
        h->block<6, 3>(co, to) += jtj.block<6, 3>(0, 6);
        h->block<3, 6>(to, co) += jtj.block<3, 6>(6, 0);
      }
    }
    for (const Distance* d : dists) {
      const Vector2d between = s.tag_state[d->a].head<2>() - s.tag_state[d->b].head<2>();
      const double len = std::max(between.norm(), 1e-12);
      const double r = (len - d->metres) / d->sigma_m * dist_scale;
      cost += r * r;
      weighted += r * r;
      if (!h) continue;
      const Vector2d dr = between / len / d->sigma_m * dist_scale;  // d r / d centre a
      for (const auto& [tag, sign] : {std::pair{d->a, 1.0}, std::pair{d->b, -1.0}}) {
        if (tag_off[tag] < 0) continue;
        g->segment<2>(tag_off[tag]) += sign * dr * r;
        for (const auto& [other, sign2] : {std::pair{d->a, 1.0}, std::pair{d->b, -1.0}}) {
          if (tag_off[other] < 0) continue;
          h->block<2, 2>(tag_off[tag], tag_off[other]) += sign * sign2 * dr * dr.transpose();
        }
      }
    }
    if (wsq) *wsq = weighted;
    return cost;
  };
  auto apply = [&](const Solution& s, const Eigen::VectorXd& delta) {
    Solution out = s;
    for (size_t c = 0; c < cams; ++c) {
      if (cam_off[c] >= 0) out.polygon_from_camera[c] = Perturb(s.polygon_from_camera[c], delta.segment<6>(cam_off[c]));
    }
    for (size_t t = 0; t < tags; ++t) {
      if (tag_off[t] >= 0) out.tag_state[t] += delta.segment<3>(tag_off[t]);
    }
    return out;
  };
  Eigen::MatrixXd h;
  Eigen::VectorXd g;
  double lambda = 1e-3;
  sol->iterations = 0;
  if (n > 0) {
    for (int it = 0; it < p.options.max_iterations; ++it) {
      const double cost = evaluate(*sol, &h, &g, nullptr);
      sol->iterations = it + 1;
      bool improved = false, done = false;
      for (int tries = 0; tries < 12 && !improved; ++tries) {
        Eigen::MatrixXd a = h;
        a.diagonal() += lambda * h.diagonal() + Eigen::VectorXd::Constant(n, 1e-12);
        const Eigen::VectorXd delta = -a.ldlt().solve(g);
        if (!delta.allFinite()) {
          lambda *= 10;
          continue;
        }
        Solution candidate = apply(*sol, delta);
        const double c2 = evaluate(candidate, nullptr, nullptr, nullptr);
        if (c2 < cost) {
          *sol = std::move(candidate);
          lambda = std::max(lambda / 10, 1e-12);
          improved = true;
          done = cost - c2 < 1e-15 * (1 + cost) || delta.norm() < 1e-13;
        } else {
          lambda *= 10;
        }
      }
      if (!improved || done) break;
    }
  }
  // Uncertainty: (J^T W J)^-1 scaled by the residual variance per degree of freedom.
  double wsq = 0;
  evaluate(*sol, &h, &g, &wsq);
  const int m = 8 * static_cast<int>(active.size()) + static_cast<int>(dists.size());
  const double variance = m > n ? wsq / (m - n) : 1.0;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
  if (n > 0) cov = h.ldlt().solve(Eigen::MatrixXd::Identity(n, n)) * variance;
  auto root = [](double v) { return v > 0 && std::isfinite(v) ? std::sqrt(v) : (v == 0 ? 0.0 : HUGE_VAL); };
  sol->tag_sigma_mm.assign(tags, 0);
  for (size_t t = 0; t < tags; ++t) {
    if (tag_off[t] >= 0) sol->tag_sigma_mm[t] = 1000 * root(cov(tag_off[t], tag_off[t]) + cov(tag_off[t] + 1, tag_off[t] + 1));
  }
  sol->camera_sigma_mm.assign(cams, 0);
  sol->camera_sigma_deg.assign(cams, 0);
  sol->camera_rms_px.assign(cams, 0);
  for (size_t c = 0; c < cams; ++c) {
    if (cam_off[c] < 0) continue;
    const int o = cam_off[c];
    sol->camera_sigma_deg[c] = root(cov(o, o) + cov(o + 1, o + 1) + cov(o + 2, o + 2)) * 180 / M_PI;
    sol->camera_sigma_mm[c] = 1000 * root(cov(o + 3, o + 3) + cov(o + 4, o + 4) + cov(o + 5, o + 5));
  }
  std::vector<double> sum(cams, 0);
  std::vector<int> count(cams, 0);
  double total = 0;
  for (int o : active) {
    const auto& ob = p.obs[o];
    const Residual8 r = ObsResidual(p.Camera(ob.camera), sol->polygon_from_camera[ob.camera], sol->tag_state[ob.tag],
                                    p.Size(ob.tag), *ob.seen);
    sum[ob.camera] += r.squaredNorm();
    count[ob.camera] += 4;
    total += r.squaredNorm();
  }
  for (size_t c = 0; c < cams; ++c) {
    if (count[c] > 0) sol->camera_rms_px[c] = std::sqrt(sum[c] / count[c]);
  }
  sol->corners = 4 * static_cast<int>(active.size());
  sol->rms_px = sol->corners > 0 ? std::sqrt(total / sol->corners) : 0;
}

Solution Solve(const Problem& p, const std::set<int>& fixed) {
  Solution s = Initialise(p, fixed);
  Adjust(p, &s);
  return s;
}

// Whether a tag's solved state came from the views (a connected camera saw it).
bool SeenByActive(const Problem& p, const Solution& s, int tag) {
  for (const auto& o : p.obs) {
    if (o.tag == tag && s.camera_active[o.camera]) return true;
  }
  return false;
}

double CentreShiftMm(const Vector3d& a, const Vector3d& b) { return 1000 * (a.head<2>() - b.head<2>()).norm(); }

}  // namespace

std::vector<vision::ObservedTag> ObserveFloorTags(const cv::Mat& gray, const geometry::CameraModel& camera,
                                                  const field::FieldLayout& layout, const vision::TagDetector& detector,
                                                  const vision::CornerRefinerOptions& refiner) {
  std::set<int> floor;
  for (const auto& t : layout.floor_tags) floor.insert(t.id);
  std::vector<vision::ObservedTag> out;
  for (const auto& d : detector.Detect(gray)) {
    if (!floor.count(d.id)) continue;
    if (const auto corners = vision::RefineCorners(gray, camera, d, refiner)) out.push_back({d.id, *corners});
  }
  return out;
}

std::optional<SurveyResult> SurveyFloor(const field::FieldLayout& layout, const std::vector<SurveyCamera>& cameras,
                                        const std::vector<TagDistance>& distances, const SurveyOptions& options,
                                        std::string* why) {
  if (!options.Check(why)) return std::nullopt;
  std::map<int, int> index;  // tag id -> floor tag index
  for (size_t t = 0; t < layout.floor_tags.size(); ++t) index[layout.floor_tags[t].id] = static_cast<int>(t);
  Problem p;
  p.layout = &layout;
  p.cameras = &cameras;
  p.options = options;
  p.obs_of_camera.resize(cameras.size());
  for (size_t c = 0; c < cameras.size(); ++c) {
    if (!cameras[c].camera.Check(why)) {
      if (why) *why = "camera " + cameras[c].name + ": " + *why;
      return std::nullopt;
    }
    for (const auto& frame : cameras[c].frames) {
      std::set<int> in_frame;
      for (const auto& seen : frame) {
        const auto it = index.find(seen.id);
        if (it == index.end() || !in_frame.insert(seen.id).second) continue;  // not a floor tag, or listed twice
        p.obs_of_camera[c].push_back(static_cast<int>(p.obs.size()));
        p.obs.push_back({static_cast<int>(c), it->second, &seen.corners});
      }
    }
  }
  std::set<int> anchors;
  if (options.anchors.empty()) {
    for (size_t t = 0; t < layout.floor_tags.size(); ++t) {
      if (layout.floor_tags[t].surveyed) anchors.insert(static_cast<int>(t));
    }
  } else {
    for (int id : options.anchors) {
      const auto it = index.find(id);
      if (it == index.end()) return util::Reject(why, "--anchors: tag " + std::to_string(id) + " is not a floor tag of the field"), std::nullopt;
      if (!layout.floor_tags[it->second].surveyed) {
        return util::Reject(why, "--anchors: tag " + std::to_string(id) + " is written surveyed: false; an anchor needs its hand-surveyed position"),
               std::nullopt;
      }
      anchors.insert(it->second);
    }
  }
  if (anchors.size() < 2) {
    return util::Reject(why, "the survey needs at least 2 anchors (hand-surveyed floor tags), got " + std::to_string(anchors.size())),
           std::nullopt;
  }
  for (const auto& d : distances) {
    const auto a = index.find(d.a), b = index.find(d.b);
    if (a == index.end() || b == index.end()) {
      return util::Reject(why, "--distances: tag " + std::to_string(a == index.end() ? d.a : d.b) + " is not a floor tag of the field"),
             std::nullopt;
    }
    if (!(d.metres > 0) || !(d.sigma_m > 0) || d.a == d.b) {
      return util::Reject(why, "--distances: " + std::to_string(d.a) + " " + std::to_string(d.b) +
                                   ": expected two different tags, a distance > 0 m and a sigma > 0 m"),
             std::nullopt;
    }
    p.distances.push_back({a->second, b->second, d.metres, d.sigma_m});
  }

  Solution sol = Solve(p, anchors);
  if (std::none_of(sol.camera_active.begin(), sol.camera_active.end(), [](bool b) { return b; })) {
    return util::Reject(why, "no camera sees an anchor: nothing ties the views to the hand-surveyed tags"), std::nullopt;
  }
  // Anchors checked by leaving each out in turn: the one the others disagree with most, beyond
  // the threshold, is dropped from the anchors, and the check repeats while 3 or more remain.
  auto threshold = [&](double sigma_mm) { return std::max(options.flag_min_mm, options.flag_sigmas * sigma_mm); };
  std::map<int, std::pair<double, double>> left_out;  // tag -> (disagreement mm, sigma mm)
  while (anchors.size() >= 3) {
    int worst = -1;
    double worst_ratio = 1;
    left_out.clear();
    for (int a : anchors) {
      std::set<int> others = anchors;
      others.erase(a);
      const Solution s = Solve(p, others);
      if (!SeenByActive(p, s, a)) continue;
      const double d = CentreShiftMm(s.tag_state[a], StateOf(layout.floor_tags[a]));
      left_out[a] = {d, s.tag_sigma_mm[a]};
      const double ratio = d / std::max(threshold(s.tag_sigma_mm[a]), 1e-12);
      if (ratio > worst_ratio) {
        worst_ratio = ratio;
        worst = a;
      }
    }
    if (worst < 0) break;
    anchors.erase(worst);
    sol = Solve(p, anchors);
  }

  SurveyResult result;
  result.layout = layout;
  result.rms_px = sol.rms_px;
  result.corners = sol.corners;
  result.iterations = sol.iterations;
  for (int a : anchors) result.anchors.push_back(layout.floor_tags[a].id);
  std::sort(result.anchors.begin(), result.anchors.end());
  for (size_t t = 0; t < layout.floor_tags.size(); ++t) {
    const auto& given = layout.floor_tags[t];
    SurveyedTag st;
    st.id = given.id;
    st.hand_surveyed = given.surveyed;
    st.tag = given;
    std::set<std::string> names;
    for (const auto& o : p.obs) {
      if (o.tag == static_cast<int>(t)) names.insert(cameras[o.camera].name);
    }
    st.cameras.assign(names.begin(), names.end());
    if (names.empty()) result.never_seen.push_back(given.id);
    const int ti = static_cast<int>(t);
    if (anchors.count(ti)) {
      st.status = TagStatus::kAnchor;
      st.tag.anchor = true;
      st.tag.sigma_mm = 0;
      if (const auto it = left_out.find(ti); it != left_out.end()) {
        st.compared = true;
        st.disagreement_mm = it->second.first;
        st.disagreement_sigma_mm = it->second.second;
      }
    } else if (sol.tag_placed[t] && SeenByActive(p, sol, ti)) {
      st.status = TagStatus::kSolved;
      st.tag = WithState(given, sol.tag_state[t]);
      st.tag.surveyed = true;
      st.tag.anchor = false;
      // A solve so exact its sigma rounds to 0 still records that it was solved, not surveyed.
      st.tag.sigma_mm = std::max(sol.tag_sigma_mm[t], 1e-6);
      if (given.surveyed) {
        st.compared = true;
        st.disagreement_mm = CentreShiftMm(sol.tag_state[t], StateOf(given));
        st.disagreement_sigma_mm = sol.tag_sigma_mm[t];
        if (st.disagreement_mm > threshold(st.disagreement_sigma_mm)) st.status = TagStatus::kFlagged;
      }
    } else {
      st.status = TagStatus::kUnsolved;
      st.tag.anchor = false;
    }
    result.layout.floor_tags[t] = st.tag;
    result.tags.push_back(st);
  }
  for (size_t c = 0; c < cameras.size(); ++c) {
    SurveyedCamera sc;
    sc.name = cameras[c].name;
    sc.connected = sol.camera_active[c];
    std::set<int> seen;
    for (int o : p.obs_of_camera[c]) seen.insert(p.obs[o].tag);
    sc.tags_seen = static_cast<int>(seen.size());
    if (sc.connected) {
      sc.polygon_from_camera = sol.polygon_from_camera[c];
      sc.rms_px = sol.camera_rms_px[c];
      sc.sigma_mm = sol.camera_sigma_mm[c];
      sc.sigma_deg = sol.camera_sigma_deg[c];
      if (cameras[c].polygon_from_camera_hint) {
        sc.hint_shift_mm = 1000 * (sc.polygon_from_camera.translation() - cameras[c].polygon_from_camera_hint->translation()).norm();
      }
    } else {
      result.unconnected.push_back(sc.name);
    }
    result.cameras.push_back(sc);
  }
  // Groups: cameras joined through every tag they share.
  std::vector<int> root(cameras.size());
  for (size_t c = 0; c < cameras.size(); ++c) root[c] = static_cast<int>(c);
  auto find = [&](int c) {
    while (root[c] != c) c = root[c] = root[root[c]];
    return c;
  };
  std::map<int, int> first_camera_of_tag;
  for (const auto& o : p.obs) {
    const auto [it, fresh] = first_camera_of_tag.emplace(o.tag, o.camera);
    if (!fresh) root[find(o.camera)] = find(it->second);
  }
  std::map<int, size_t> group_of_root;
  for (size_t c = 0; c < cameras.size(); ++c) {
    const int r = find(static_cast<int>(c));
    if (!group_of_root.count(r)) {
      group_of_root[r] = result.groups.size();
      result.groups.emplace_back();
    }
    result.groups[group_of_root[r]].cameras.push_back(cameras[c].name);
  }
  for (int a : anchors) {
    std::set<size_t> in;
    for (const auto& o : p.obs) {
      if (o.tag == a) in.insert(group_of_root[find(o.camera)]);
    }
    for (size_t g : in) result.groups[g].anchors.push_back(layout.floor_tags[a].id);
  }
  for (auto& g : result.groups) std::sort(g.anchors.begin(), g.anchors.end());
  return result;
}

}  // namespace birdseye::calib
