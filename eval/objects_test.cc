#include "eval/objects.h"

#include <gtest/gtest.h>

namespace birdseye::eval {
namespace {

// Standing still for 10 s, sampled at 10 Hz.
std::vector<Pose2> Still(double x, double y) {
  std::vector<Pose2> v;
  for (int i = 0; i <= 100; ++i) v.push_back({i * 0.1, x, y, 0});
  return v;
}

TEST(Objects, HallucinationsAndOversightsWithinTheRadius) {
  std::map<std::string, std::vector<Pose2>> truth = {{"r1", Still(0, 0)}, {"r2", Still(1, 0)}, {"r3", Still(0, 2)}};
  // r1 sees r2 10 cm off (matched), a phantom ball far from anything (hallucination), and
  // misses r3 (oversight); then a second belief reporting nothing: two more oversights.
  std::vector<ObjectBelief> beliefs = {{1.0, {{"robot", 1.1, 0}, {"ball", 3, 3}}}, {2.0, {}}};
  const auto r = EvaluateObjects("r1", beliefs, truth, {});
  EXPECT_EQ(r.beliefs, 2u);
  EXPECT_EQ(r.believed, 2u);
  EXPECT_EQ(r.truth, 4u);
  EXPECT_EQ(r.matched, 1u);
  EXPECT_EQ(r.hallucinations, 1u);
  EXPECT_EQ(r.oversights, 3u);
  EXPECT_NEAR(r.match_error_m.mean, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(r.HallucinationRate(), 0.5);
  EXPECT_DOUBLE_EQ(r.OversightRate(), 0.75);
}

TEST(Objects, RadiusAndNamedLabelsAndViewRadius) {
  std::map<std::string, std::vector<Pose2>> truth = {{"r1", Still(0, 0)}, {"r2", Still(1, 0)}, {"r3", Still(5, 0)}};
  // 0.31 m off is outside the default 0.3 m; a label naming r3 cannot match r2.
  auto r = EvaluateObjects("r1", {{1.0, {{"ball", 1.31, 0}}}}, truth, {});
  EXPECT_EQ(r.matched, 0u);
  EXPECT_EQ(r.hallucinations, 1u);
  r = EvaluateObjects("r1", {{1.0, {{"r3", 1.0, 0}}}}, truth, {});
  EXPECT_EQ(r.matched, 0u);
  // With a 2 m view radius r3 (5 m away) is not expected: only r2 can be overseen.
  ObjectOptions o;
  o.view_radius_m = 2;
  r = EvaluateObjects("r1", {{1.0, {{"r2", 1.05, 0}}}}, truth, o);
  EXPECT_EQ(r.truth, 1u);
  EXPECT_EQ(r.matched, 1u);
  EXPECT_EQ(r.oversights, 0u);
  // A believed r2 while birdseye has no truth of r2 is unverifiable, not a hallucination.
  auto gap = truth;
  gap["r2"] = {{0, 1, 0, 0}, {0.1, 1, 0, 0}};
  r = EvaluateObjects("r1", {{1.0, {{"r2", 1.0, 0}, {"ghost", 7, 7}}}}, gap, {});
  EXPECT_EQ(r.unverifiable, 1u);
  EXPECT_EQ(r.believed, 1u);
  EXPECT_EQ(r.hallucinations, 1u);
  // Outside the truth's time span nothing is evaluated.
  r = EvaluateObjects("r1", {{50.0, {{"r2", 1.0, 0}}}}, truth, {});
  EXPECT_EQ(r.beliefs, 0u);
}

}  // namespace
}  // namespace birdseye::eval
