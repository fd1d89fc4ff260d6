#include "core/geometry/trajectory.h"

#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::geometry {
namespace {

// A robot on a circle of radius 0.35 m at 1 m/s, sampled at 10 Hz as birdseye's tracks are.
Pose2 OnCircle(double t, bool rates) {
  const double r = 0.35, w = 1.0 / r, a = w * t;
  Pose2 p{t, r * std::cos(a), r * std::sin(a), a + M_PI / 2};
  if (rates) {
    p.has_rates = true;
    p.vx = -r * w * std::sin(a);
    p.vy = r * w * std::cos(a);
    p.yaw_rate = w;
  }
  return p;
}

TEST(Trajectory, HermiteInterpolationFollowsATurnWhereLinearCutsIt) {
  std::vector<Pose2> linear, hermite;
  for (int k = 0; k <= 20; ++k) {
    linear.push_back(OnCircle(0.1 * k, false));
    hermite.push_back(OnCircle(0.1 * k, true));
  }
  double worst_linear = 0, worst_hermite = 0, worst_yaw = 0;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.005 + 0.01 * k;
    const Pose2 truth = OnCircle(t, false);
    const auto l = Interpolate(linear, t, 0.2), h = Interpolate(hermite, t, 0.2);
    ASSERT_TRUE(l && h);
    worst_linear = std::max(worst_linear, std::hypot(l->x - truth.x, l->y - truth.y));
    worst_hermite = std::max(worst_hermite, std::hypot(h->x - truth.x, h->y - truth.y));
    worst_yaw = std::max(worst_yaw, std::abs(std::remainder(h->yaw - truth.yaw, 2 * M_PI)));
  }
  // The chord sags r (1 - cos(w dt / 2)) = 3.6 mm below the arc; the cubic stays within 10 um.
  EXPECT_NEAR(worst_linear, 0.35 * (1 - std::cos(0.1 / 0.35 / 2)), 2e-4);
  EXPECT_LT(worst_hermite, 1e-5);
  EXPECT_LT(worst_yaw, 1e-9);  // linear yaw is exact at a constant yaw rate
}

TEST(Trajectory, LinearWithoutRatesAndGapsAreNotBridged) {
  const std::vector<Pose2> a = {{1.0, 0, 0, 3.1}, {2.0, 1, 2, -3.1}};
  const auto mid = Interpolate(a, 1.5, 2.0);
  ASSERT_TRUE(mid);
  EXPECT_DOUBLE_EQ(mid->x, 0.5);
  EXPECT_NEAR(std::abs(mid->yaw), M_PI, 1e-12);  // across +-pi the short way
  EXPECT_FALSE(Interpolate(a, 1.5, 0.5));
  EXPECT_FALSE(Interpolate(a, 0.5, 2.0));
}

TEST(Trajectory, ParseTrajectoryReadsTumAndCsvTextAndNamesTheSource) {
  const auto tum = ParseTrajectory("# t x y z qx qy qz qw\n1.0 2 3 0 0 0 0.7071067811865476 0.7071067811865476\n0.5 1 1 0 0 0 0 1\n", "a.tum");
  ASSERT_EQ(tum.size(), 2u);
  EXPECT_EQ(tum[0].t, 0.5);  // sorted by time
  EXPECT_NEAR(tum[1].yaw, M_PI / 2, 1e-12);
  const auto csv = ParseTrajectory("t,x,y,yaw\n0,1,2,0.5\n", "b.csv");
  ASSERT_EQ(csv.size(), 1u);
  EXPECT_EQ(csv[0].yaw, 0.5);
  try {
    ParseTrajectory("0 1 2\n", "c.tum");
    FAIL() << "a short TUM row was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("c.tum"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 1"), std::string::npos) << e.what();
  }
}

std::string LoadError(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  try {
    LoadTrajectory(path);
  } catch (const util::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Trajectory, NumbersOutOfRangeAndEmptyFilesAreRefused) {
  EXPECT_EQ(LoadError("ok.csv", "t,x,y,yaw\n1,0,0,0\n"), "");
  EXPECT_NE(LoadError("nan.csv", "t,x,y,yaw\n1,nan,0,0\n").find("line 2 column x: expected a number, got 'nan'"), std::string::npos);
  EXPECT_NE(LoadError("huge.csv", "1,1e300,0,0\n").find("line 1 column x: expected a finite number in [-10000, 10000] m, got 1e+300"),
            std::string::npos);
  EXPECT_NE(LoadError("t.csv", "1e300,0,0,0\n").find("line 1 column t: expected a finite number"), std::string::npos);
  EXPECT_NE(LoadError("q.tum", "1 0 0 0 0 0 0 0\n").find("line 1 columns qx qy qz qw: expected a unit quaternion"), std::string::npos);
  EXPECT_NE(LoadError("z.tum", "1 0 0 1e9 0 0 0 1\n").find("line 1 column z"), std::string::npos);
  EXPECT_NE(LoadError("empty.csv", "").find("no poses in the trajectory file"), std::string::npos);
  EXPECT_NE(LoadError("header.csv", "t,x,y,yaw\n").find("no poses"), std::string::npos);
}

}  // namespace
}  // namespace birdseye::geometry
