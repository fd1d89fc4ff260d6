#include "aggregator/tracker.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include <Eigen/Dense>

#include "core/geometry/pose.h"
#include "core/util/config_error.h"

namespace birdseye::aggregator {

bool TrackerOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(accel_sigma > 0)) return fail("--accel-sigma must be > 0 m/s^2");
  if (!(yaw_accel_sigma > 0)) return fail("--yaw-accel-sigma must be > 0 rad/s^2");
  if (!(gate_chi2 > 0)) return fail("--gate-chi2 must be > 0");
  if (!(reject_chi2 > gate_chi2)) return fail("--reject-chi2 must be > --gate-chi2");
  if (!(min_position_sigma >= 0)) return fail("--min-position-sigma must be >= 0 m");
  if (!(min_yaw_sigma >= 0)) return fail("--min-yaw-sigma must be >= 0 rad");
  if (!(reorder_window_s >= 0)) return fail("--reorder-window must be >= 0 s");
  return true;
}

Tracker::Tracker(const TrackerOptions& options) : options_(options) {}

void Tracker::Predict(const TrackerOptions& o, double dt, Vec* x, Mat* p) {
  if (dt <= 0) return;
  Mat f = Mat::Identity();
  f(0, 3) = f(1, 4) = f(2, 5) = dt;
  *x = f * *x;
  (*x)[2] = geometry::WrapAngle((*x)[2]);
  // Discrete white-acceleration noise per axis.
  Mat q = Mat::Zero();
  const double dt2 = dt * dt, dt3 = dt2 * dt / 2, dt4 = dt2 * dt2 / 4;
  for (int axis = 0; axis < 3; ++axis) {
    const double s2 = axis < 2 ? o.accel_sigma * o.accel_sigma : o.yaw_accel_sigma * o.yaw_accel_sigma;
    q(axis, axis) = dt4 * s2;
    q(axis, axis + 3) = q(axis + 3, axis) = dt3 * s2;
    q(axis + 3, axis + 3) = dt2 * s2;
  }
  *p = f * *p * f.transpose() + q;
}

void Tracker::PredictTo(int64_t t_ns, Vec* x, Mat* p) const {
  *x = x_;
  *p = p_;
  Predict(options_, (t_ns - t_ns_) * 1e-9, x, p);
}

bool Tracker::StateAt(int64_t t_ns, Vec* x, Mat* p) const {
  if (t_ns >= t_ns_) {
    PredictTo(t_ns, x, p);
    return true;
  }
  // Snapshots are in time order; the last one at or before t_ns.
  const auto after = std::upper_bound(history_.begin(), history_.end(), t_ns,
                                      [](int64_t t, const Snapshot& s) { return t < s.t_ns; });
  if (after == history_.begin()) return false;
  const Snapshot& base = *std::prev(after);
  *x = base.x;
  *p = base.p;
  Predict(options_, (t_ns - base.t_ns) * 1e-9, x, p);
  return true;
}

UpdateResult Tracker::Apply(const Measurement& m) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Zero();
  r.topLeftCorner<2, 2>() = m.cov_xy;
  r(0, 0) = std::max(r(0, 0), options_.min_position_sigma * options_.min_position_sigma);
  r(1, 1) = std::max(r(1, 1), options_.min_position_sigma * options_.min_position_sigma);
  r(2, 2) = std::max(m.yaw_var, options_.min_yaw_sigma * options_.min_yaw_sigma);
  if (!initialised_) {
    x_ = Vec::Zero();
    x_ << m.x, m.y, m.yaw, 0, 0, 0;
    p_ = Mat::Zero();
    p_.topLeftCorner<3, 3>() = r;
    // Unknown velocity: a walking-pace prior.
    p_(3, 3) = p_(4, 4) = 1.0;
    p_(5, 5) = 4.0;
    t_ns_ = m.t_ns;
    initialised_ = true;
    ++updates_;
    return UpdateResult::kApplied;
  }
  Predict(options_, (m.t_ns - t_ns_) * 1e-9, &x_, &p_);
  t_ns_ = std::max(t_ns_, m.t_ns);
  Eigen::Matrix<double, 3, 6> h = Eigen::Matrix<double, 3, 6>::Zero();
  h(0, 0) = h(1, 1) = h(2, 2) = 1;
  Eigen::Vector3d innovation(m.x - x_[0], m.y - x_[1], geometry::WrapAngle(m.yaw - x_[2]));
  Eigen::Matrix3d s = h * p_ * h.transpose() + r;
  const double d2 = innovation.dot(s.ldlt().solve(innovation));
  UpdateResult result = UpdateResult::kApplied;
  if (d2 > options_.reject_chi2) {
    ++rejected_;
    return UpdateResult::kRejected;
  }
  if (d2 > options_.gate_chi2) {
    // Bounded influence (Huber): the weight falls as 1/d past the gate.
    r *= std::sqrt(d2 / options_.gate_chi2);
    s = h * p_ * h.transpose() + r;
    result = UpdateResult::kDownWeighted;
  }
  const Eigen::Matrix<double, 6, 3> k = p_ * h.transpose() * s.inverse();
  x_ += k * innovation;
  x_[2] = geometry::WrapAngle(x_[2]);
  const Mat i_kh = Mat::Identity() - k * h;
  p_ = i_kh * p_ * i_kh.transpose() + k * r * k.transpose();  // Joseph form
  ++updates_;
  return result;
}

UpdateResult Tracker::Add(const Measurement& m) {
  if (!initialised_ || m.t_ns >= t_ns_) {
    const UpdateResult r = Apply(m);
    if (r != UpdateResult::kRejected) history_.push_back({t_ns_, x_, p_, initialised_, m});
    while (!history_.empty() && (t_ns_ - history_.front().t_ns) * 1e-9 > options_.reorder_window_s) history_.pop_front();
    return r;
  }
  // Late: rewind to the last snapshot before it and replay everything after, in time order.
  if ((t_ns_ - m.t_ns) * 1e-9 > options_.reorder_window_s || history_.empty() || m.t_ns < history_.front().t_ns) {
    return UpdateResult::kTooLate;
  }
  std::vector<std::pair<Measurement, bool>> replay;  // measurement, is the late one
  while (!history_.empty() && history_.back().t_ns > m.t_ns) {
    replay.emplace_back(history_.back().m, false);
    history_.pop_back();
  }
  const Snapshot& base = history_.back();
  x_ = base.x;
  p_ = base.p;
  t_ns_ = base.t_ns;
  initialised_ = base.initialised;
  replay.emplace_back(m, true);
  std::stable_sort(replay.begin(), replay.end(), [](const auto& a, const auto& b) { return a.first.t_ns < b.first.t_ns; });
  UpdateResult result = UpdateResult::kApplied;
  for (const auto& [r, late] : replay) {
    const UpdateResult u = Apply(r);
    if (!late && u != UpdateResult::kRejected) --updates_;  // counted when first applied
    if (late) result = u;
    if (u != UpdateResult::kRejected) history_.push_back({t_ns_, x_, p_, initialised_, r});
  }
  return result;
}

}  // namespace birdseye::aggregator
