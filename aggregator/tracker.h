#pragma once
// One robot's track: a constant-velocity Kalman filter on (x, y, yaw) with yaw wrapped, fed by
// zone measurements with their covariances. Two measurements of the same instant fuse to the
// covariance-weighted mean (in one dimension exactly eqs. 10-11 of the AGILO fusion paper:
// x = (s2^2 x1 + s1^2 x2) / (s1^2 + s2^2), s^2 = s1^2 s2^2 / (s1^2 + s2^2)). Outliers are handled
// by a bounded-influence weight: past the gate the measurement covariance is inflated in
// proportion to its Mahalanobis distance, far past it the measurement is rejected. Late
// measurements within a window are put in time order by rewinding to a saved state and
// replaying. The clock is injected: nothing here reads the time.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include <Eigen/Core>

namespace birdseye::aggregator {

struct TrackerOptions {
  double accel_sigma = 2.0;        // white acceleration noise, m/s^2
  double yaw_accel_sigma = 6.0;    // rad/s^2
  double gate_chi2 = 13.8;         // Mahalanobis^2 (3 dof, ~99.7 %) past which weight falls off
  double reject_chi2 = 400.0;      // Mahalanobis^2 past which a measurement is rejected
  double min_position_sigma = 0.0005;  // floor on measurement sigma, m (covariances from nodes can be tiny)
  double min_yaw_sigma = 0.001;    // rad
  double reorder_window_s = 0.5;   // how late a measurement may arrive and still be put in order, s
  // True when every field is in range; otherwise false with *why naming the option as the
  // command line spells it (--accel-sigma, ...) and its accepted range.
  bool Check(std::string* why = nullptr) const;
};

struct Measurement {
  int64_t t_ns = 0;  // capture time, aggregator clock
  double x = 0, y = 0, yaw = 0;
  Eigen::Matrix2d cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
  double yaw_var = 1e-4;
  std::string zone;
};

enum class UpdateResult { kApplied, kDownWeighted, kRejected, kTooLate };

// State vector: x, y, yaw, vx, vy, yaw_rate.
class Tracker {
 public:
  using Vec = Eigen::Matrix<double, 6, 1>;
  using Mat = Eigen::Matrix<double, 6, 6>;

  explicit Tracker(const TrackerOptions& options = {});

  // Adds a measurement (in any order within the reorder window).
  UpdateResult Add(const Measurement& m);
  // State and covariance predicted to t_ns (the filter itself is not changed).
  void PredictTo(int64_t t_ns, Vec* x, Mat* p) const;
  // The filter's estimate at t_ns from the measurements up to t_ns: at or after the newest
  // measurement the prediction to t_ns; earlier, the state saved after the last measurement at
  // or before t_ns, predicted to t_ns (so a late frame's instant gets the state of that instant,
  // not a newer one). False, with *x and *p unchanged, when t_ns is older than the reorder
  // window keeps.
  bool StateAt(int64_t t_ns, Vec* x, Mat* p) const;

  bool initialised() const { return initialised_; }
  int64_t last_time_ns() const { return t_ns_; }
  uint64_t updates() const { return updates_; }
  uint64_t rejected() const { return rejected_; }

 private:
  struct Snapshot {
    int64_t t_ns;
    Vec x;
    Mat p;
    bool initialised;
    Measurement m;  // the measurement applied to reach this snapshot
  };
  UpdateResult Apply(const Measurement& m);
  static void Predict(const TrackerOptions& o, double dt, Vec* x, Mat* p);

  TrackerOptions options_;
  bool initialised_ = false;
  int64_t t_ns_ = 0;
  Vec x_ = Vec::Zero();
  Mat p_ = Mat::Identity();
  uint64_t updates_ = 0, rejected_ = 0;
  std::deque<Snapshot> history_;  // state after each applied measurement, oldest first
};

}  // namespace birdseye::aggregator
