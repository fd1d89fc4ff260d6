#include "eval/selfloc.h"

#include <cmath>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::eval {
namespace {

std::vector<Pose2> Circle(double dt, double seconds) {
  std::vector<Pose2> out;
  for (double t = 0; t <= seconds + 1e-9; t += dt) out.push_back({t, 2 + std::cos(0.5 * t), 1 + std::sin(0.5 * t), 0.5 * t + M_PI / 2});
  return out;
}

TEST(Selfloc, AnInjectedFiveCentimetreBiasIsReported) {
  const auto truth = Circle(1.0 / 30, 20);
  auto belief = Circle(0.1, 19.9);  // another rate: truth is interpolated at belief times
  for (auto& p : belief) p.x += 0.05;
  const auto r = EvaluateSelfloc("r1", truth, belief, {});
  EXPECT_EQ(r.matched, belief.size());
  EXPECT_NEAR(r.position_m.mean, 0.05, 2e-4);  // linear interpolation of an arc: tiny chord error
  EXPECT_NEAR(r.position_m.rmse, 0.05, 2e-4);
  EXPECT_NEAR(r.bias_x_m, 0.05, 2e-4);
  EXPECT_NEAR(r.bias_y_m, 0.0, 2e-4);
  EXPECT_LT(r.position_m.std, 2e-4);
  // A constant offset in the world frame makes small relative errors only (heading unchanged).
  EXPECT_LT(r.heading_deg.rmse, 0.05);
  EXPECT_LT(r.rpe_rot_deg.rmse, 0.05);
}

TEST(Selfloc, NoiseGivesItsRmseAndRpeSeesJitter) {
  const auto truth = Circle(0.01, 10);
  auto belief = Circle(0.1, 10);
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 0.01);
  for (auto& p : belief) {
    p.x += n(rng);
    p.y += n(rng);
  }
  const auto r = EvaluateSelfloc("r1", truth, belief, {});
  EXPECT_NEAR(r.position_m.rmse, 0.01 * std::sqrt(2.0), 0.003);  // 2D Gaussian: RMSE = sigma * sqrt(2)
  EXPECT_NEAR(r.rpe_trans_m.rmse, 0.02, 0.005);                  // differences of two poses: sigma * 2
}

TEST(Selfloc, HeadingOffsetAndTimeOffset) {
  const auto truth = Circle(0.05, 10);
  auto belief = Circle(0.05, 10);
  for (auto& p : belief) p.yaw += 3 * M_PI / 180;
  auto r = EvaluateSelfloc("r1", truth, belief, {});
  EXPECT_NEAR(r.heading_deg.mean, 3.0, 1e-6);
  EXPECT_NEAR(r.position_m.mean, 0.0, 1e-9);
  // A robot clock 0.5 s behind: unmatched at the end, fixed by --time-offset.
  auto late = Circle(0.05, 10);
  for (auto& p : late) p.t -= 0.5;
  r = EvaluateSelfloc("r1", truth, late, {});
  EXPECT_GT(r.position_m.mean, 0.1);
  SelflocOptions o;
  o.time_offset_s = 0.5;
  r = EvaluateSelfloc("r1", truth, late, o);
  EXPECT_LT(r.position_m.mean, 1e-6);
}

TEST(Trajectory, ReadsTumAndCsvAndNamesBadLines) {
  const std::string tum = testing::TempDir() + "t.tum", csv = testing::TempDir() + "b.csv", bad = testing::TempDir() + "bad.tum";
  std::ofstream(tum) << "1.0 0.5 0.25 0 0 0 0.70710678 0.70710678\n2.0 1.5 0.25 0 0 0 0 1\n";
  std::ofstream(csv) << "t,x,y,yaw\n1.5,1.0,0.25,0.1\n";
  std::ofstream(bad) << "1.0 0.5 0.25\n";
  const auto a = LoadTrajectory(tum);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_NEAR(a[0].yaw, M_PI / 2, 1e-6);
  const auto mid = Interpolate(a, 1.5, 2.0);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->x, 1.0, 1e-12);
  EXPECT_NEAR(mid->yaw, M_PI / 4, 1e-6);
  EXPECT_FALSE(Interpolate(a, 1.5, 0.5));  // gap longer than allowed
  EXPECT_FALSE(Interpolate(a, 2.5, 2.0));
  EXPECT_EQ(LoadTrajectory(csv).size(), 1u);
  try {
    LoadTrajectory(bad);
    FAIL();
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("line 1: expected 8 TUM columns"), std::string::npos) << e.what();
  }
  // Comments, blank lines and a header anywhere before the first pose; a bad cell is named by
  // line and column.
  const std::string commented = testing::TempDir() + "c.csv", bad_cell = testing::TempDir() + "bad_cell.csv";
  std::ofstream(commented) << "# exported by hand\n\nt,x,y,yaw\n2.0, 1.0 ,0.5,0.25\n1.0,0,0,0\n";
  std::ofstream(bad_cell) << "t,x,y,yaw\n1.0,0,0,0\n2.0,1.0,oops,0\n";
  const auto c = LoadTrajectory(commented);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].t, 1.0);  // sorted by time
  EXPECT_EQ(c[1].x, 1.0);
  EXPECT_EQ(c[1].yaw, 0.25);
  try {
    LoadTrajectory(bad_cell);
    FAIL();
  } catch (const util::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), bad_cell + ": line 3 column y: expected a number, got 'oops'");
  }
  const std::string md = SelflocMarkdown({EvaluateSelfloc("r9", a, a, {})});
  EXPECT_NE(md.find("| r9 | 2 |"), std::string::npos) << md;
}

}  // namespace
}  // namespace birdseye::eval
