#include "eval/lanes.h"

#include <cmath>

#include <gtest/gtest.h>

namespace birdseye::eval {
namespace {

TEST(Lanes, ARobotDrivingAKnownLaneReportsTheKnownTimeInside) {
  field::Lane lane{"straight", 0.2, {{0, 1}, {10, 1}}};
  // 10 s at 0.5 m/s along x: 4 s on the centre line, 2 s 5 cm left, then 4 s 30 cm right (out).
  std::vector<Pose2> tr;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    const double y = t < 4 ? 1.0 : t < 6 ? 1.05 : 0.7;
    tr.push_back({t, 0.5 * t, y, 0});
  }
  const auto r = EvaluateLane("r1", tr, lane);
  EXPECT_NEAR(r.duration_s, 10.0, 1e-9);
  EXPECT_NEAR(r.inside_s, 6.0, 1e-9);
  EXPECT_NEAR(r.offset_m.mean, (40 * 0.0 + 20 * 0.05) / 60, 1e-9);  // samples at t < 6 (60 of them)
  EXPECT_NEAR(r.max_abs_offset_m, 0.05, 1e-12);
  // 98 straight steps of 5 cm and two diagonal ones where the robot moves sideways.
  EXPECT_NEAR(r.path_length_m, 98 * 0.05 + std::hypot(0.05, 0.05) + std::hypot(0.05, 0.35), 1e-9);
  EXPECT_NEAR(r.average_speed, r.path_length_m / 10.0, 1e-12);
  const std::string md = LanesMarkdown({r});
  EXPECT_NE(md.find("| r1 | straight | 6.00 | 60.0 |"), std::string::npos) << md;
}

TEST(Lanes, ATurnsDeviationFromTheReferencePathIsMeasuredApart) {
  // Reference: 2 m straight along x, a quarter circle of radius 0.5 m, then 2 m up.
  std::vector<Eigen::Vector2d> ref;
  for (int i = 0; i <= 20; ++i) ref.push_back({0.1 * i, 0});
  for (int i = 1; i <= 20; ++i) {
    const double a = -M_PI / 2 + M_PI / 2 * i / 20;
    ref.push_back({2 + 0.5 * std::cos(a), 0.5 + 0.5 * std::sin(a)});
  }
  for (int i = 1; i <= 20; ++i) ref.push_back({2.5, 0.5 + 0.1 * i});
  // The drive follows the straights exactly and cuts the turn 4 cm inside (radius 0.46 m).
  std::vector<Pose2> tr;
  double t = 0;
  for (int i = 0; i <= 19; ++i) tr.push_back({t += 0.1, 0.1 * i, 0, 0});
  for (int i = 3; i <= 17; ++i) {
    const double a = -M_PI / 2 + M_PI / 2 * i / 20;
    tr.push_back({t += 0.1, 2 + 0.46 * std::cos(a), 0.5 + 0.46 * std::sin(a), 0});
  }
  for (int i = 2; i <= 20; ++i) tr.push_back({t += 0.1, 2.5, 0.5 + 0.1 * i, 0});
  const auto r = EvaluatePath("r1", tr, "ref", ref);
  EXPECT_EQ(r.turn_poses, 15u);
  // The polyline's chords sit inside the arc by at most r (1 - cos(pi/80)) = 0.4 mm.
  EXPECT_NEAR(r.turn_deviation_m.mean, 0.04, 0.0005);
  EXPECT_NEAR(r.turn_deviation_m.max, 0.04, 0.0005);
  EXPECT_NEAR(r.deviation_m.max, 0.04, 0.0005);
  EXPECT_NEAR(r.deviation_m.mean, 0.04 * 15 / tr.size(), 0.0005);
}

}  // namespace
}  // namespace birdseye::eval
