#include "aggregator/tracker.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "core/geometry/pose.h"

namespace birdseye::aggregator {
namespace {

Measurement M(int64_t t_ns, double x, double y, double yaw, double sigma, double yaw_sigma = 0.01) {
  Measurement m;
  m.t_ns = t_ns;
  m.x = x;
  m.y = y;
  m.yaw = yaw;
  m.cov_xy = Eigen::Matrix2d::Identity() * sigma * sigma;
  m.yaw_var = yaw_sigma * yaw_sigma;
  return m;
}

TEST(Tracker, TwoSimultaneousMeasurementsFuseByTheirVariances) {
  // Eqs. 10-11: x = (s2^2 x1 + s1^2 x2) / (s1^2 + s2^2), s^2 = s1^2 s2^2 / (s1^2 + s2^2).
  Tracker t;
  const double s1 = 0.004, s2 = 0.002, x1 = 1.000, x2 = 1.006;
  t.Add(M(1000, x1, 2.0, 0.1, s1));
  t.Add(M(1000, x2, 2.0, 0.1, s2));
  Tracker::Vec x;
  Tracker::Mat p;
  t.PredictTo(1000, &x, &p);
  EXPECT_NEAR(x[0], (s2 * s2 * x1 + s1 * s1 * x2) / (s1 * s1 + s2 * s2), 1e-12);
  EXPECT_NEAR(p(0, 0), s1 * s1 * s2 * s2 / (s1 * s1 + s2 * s2), 1e-15);
  EXPECT_NEAR(x[1], 2.0, 1e-12);
}

TEST(Tracker, FollowsConstantVelocityAndSmoothsJitter) {
  Tracker t;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.002);
  for (int i = 0; i < 90; ++i) {
    const double s = i / 30.0;
    t.Add(M(static_cast<int64_t>(s * 1e9), 0.5 + 0.8 * s + noise(rng), 1.0 - 0.3 * s + noise(rng), 0.4, 0.002));
  }
  Tracker::Vec x;
  Tracker::Mat p;
  const double s = 89 / 30.0;
  t.PredictTo(static_cast<int64_t>(s * 1e9), &x, &p);
  EXPECT_NEAR(x[3], 0.8, 0.05);
  EXPECT_NEAR(x[4], -0.3, 0.05);
  EXPECT_LT(std::hypot(x[0] - (0.5 + 0.8 * s), x[1] - (1.0 - 0.3 * s)), 0.002);
  // Prediction ahead by 0.1 s moves along the velocity.
  Tracker::Vec ahead;
  t.PredictTo(static_cast<int64_t>((s + 0.1) * 1e9), &ahead, &p);
  EXPECT_NEAR(ahead[0] - x[0], 0.08, 0.01);
}

TEST(Tracker, OutliersAreDownWeightedOrRejected) {
  TrackerOptions no_gate;
  no_gate.gate_chi2 = 1e9;
  no_gate.reject_chi2 = 2e9;
  Tracker t, plain(no_gate);
  for (int i = 0; i < 10; ++i) {
    t.Add(M(i * 33'000'000, 1.0, 1.0, 0, 0.002));
    plain.Add(M(i * 33'000'000, 1.0, 1.0, 0, 0.002));
  }
  EXPECT_EQ(t.Add(M(10 * 33'000'000, 1.5, 1.0, 0, 0.002)), UpdateResult::kRejected);  // 50 cm jump
  EXPECT_EQ(t.rejected(), 1u);
  // A 6 cm disagreement: past the gate, used with a bounded weight, so it pulls the estimate
  // less than a plain Kalman update does.
  EXPECT_EQ(t.Add(M(11 * 33000000, 1.06, 1.0, 0, 0.002)), UpdateResult::kDownWeighted);
  EXPECT_EQ(plain.Add(M(11 * 33000000, 1.06, 1.0, 0, 0.002)), UpdateResult::kApplied);
  Tracker::Vec x, xp;
  Tracker::Mat p;
  t.PredictTo(11 * 33'000'000, &x, &p);
  plain.PredictTo(11 * 33'000'000, &xp, &p);
  EXPECT_GT(x[0], 1.0);
  EXPECT_LT(x[0] - 1.0, 0.9 * (xp[0] - 1.0));
}

TEST(Tracker, LateMeasurementsWithinTheWindowGiveTheInOrderResult) {
  std::vector<Measurement> ms;
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0, 0.003);
  for (int i = 0; i < 60; ++i) ms.push_back(M(i * 20'000'000, 0.02 * i + noise(rng), 0.5 + noise(rng), 0.01 * i, 0.003));
  Tracker ordered, shuffled;
  for (const auto& m : ms) ordered.Add(m);
  // Swap neighbours: every other measurement arrives one step late.
  std::vector<Measurement> late = ms;
  for (size_t i = 2; i + 1 < late.size(); i += 2) std::swap(late[i], late[i + 1]);
  for (const auto& m : late) EXPECT_NE(shuffled.Add(m), UpdateResult::kTooLate);
  Tracker::Vec a, b;
  Tracker::Mat pa, pb;
  ordered.PredictTo(59 * 20'000'000, &a, &pa);
  shuffled.PredictTo(59 * 20'000'000, &b, &pb);
  EXPECT_LT((a - b).norm(), 1e-9);
  EXPECT_LT((pa - pb).norm(), 1e-12);
  // Older than the window: refused, state untouched.
  EXPECT_EQ(shuffled.Add(M(0, 5, 5, 0, 0.003)), UpdateResult::kTooLate);
}

TEST(Tracker, StateAtAPastInstantIsTheStateOfThatInstant) {
  // 1 m/s along x, 50 Hz, exact measurements; a filter fed only up to an instant must agree
  // with the full filter's state at that instant.
  Tracker full, upto;
  for (int i = 0; i < 40; ++i) {
    const Measurement m = M(i * 20'000'000, 0.02 * i, 0.5, 0, 0.001);
    full.Add(m);
    if (i <= 25) upto.Add(m);
  }
  Tracker::Vec past, expected;
  Tracker::Mat p_past, p_expected;
  ASSERT_TRUE(full.StateAt(25 * 20'000'000, &past, &p_past));
  upto.PredictTo(25 * 20'000'000, &expected, &p_expected);
  EXPECT_LT((past - expected).norm(), 1e-12);
  EXPECT_NEAR(past[0], 0.5, 0.002);  // not the newest x (0.78 m)
  // Between two measurements: the earlier one's state predicted on.
  ASSERT_TRUE(full.StateAt(25 * 20'000'000 + 10'000'000, &past, &p_past));
  EXPECT_NEAR(past[0], 0.51, 0.002);
  // At or after the newest: the prediction, as PredictTo.
  full.PredictTo(45 * 20'000'000, &expected, &p_expected);
  ASSERT_TRUE(full.StateAt(45 * 20'000'000, &past, &p_past));
  EXPECT_EQ(past, expected);
  // Older than the reorder window (0.5 s before the newest 0.78 s): not known.
  EXPECT_FALSE(full.StateAt(5 * 20'000'000, &past, &p_past));
}

TEST(Tracker, YawWrapsAcrossPi) {
  Tracker t;
  for (int i = 0; i < 30; ++i) {
    const double yaw = geometry::WrapAngle(3.0 + 0.02 * i);  // crosses +pi to -pi
    t.Add(M(i * 33'000'000, 1, 1, yaw, 0.002));
  }
  Tracker::Vec x;
  Tracker::Mat p;
  t.PredictTo(29 * 33'000'000, &x, &p);
  EXPECT_NEAR(geometry::WrapAngle(x[2] - geometry::WrapAngle(3.0 + 0.58)), 0, 0.01);
  EXPECT_NEAR(x[5], 0.02 * 30, 0.1);  // rad/s
}

}  // namespace
}  // namespace birdseye::aggregator
