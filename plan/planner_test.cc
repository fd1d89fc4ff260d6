#include "plan/planner.h"

#include <cmath>

#include <gtest/gtest.h>

namespace birdseye::plan {
namespace {

DetectionModel Linear() {
  // Probability rises linearly from 0 at 10 px to 1 at 30 px; error 2 mm at 10 px, 0.2 mm at 30.
  DetectionModel m;
  m.source = "test";
  m.points = {{10, 0, 0.002}, {30, 1, 0.0002}, {60, 1, 0.0001}};
  return m;
}

// Nadir pinhole over a floor: the floor is parallel to the image, so every tag spans
// size * fx / depth pixels wherever it lies -- the worst point equals the average.
TEST(Planner, PinholeGridOverlapAndPixelsPerTagFollowFromGeometry) {
  PlanInput in;
  in.room_width = 6;
  in.room_length = 4;
  in.camera_height = 2.2;
  in.tag_height = 0.1;
  in.tag_size = 0.1;
  in.camera_price = 100;
  in.camera = MakeCamera(geometry::LensModel::kPinhole, 1280, 720, 70);
  const double d = 2.1, fx = 640 / std::tan(35 * M_PI / 180);
  const Plan p = MakePlan(in, Linear(), 0.1);
  // Footprint: the image's pixel centres 0..1279 span 1279 px; 2 d tan(35) scaled accordingly.
  EXPECT_NEAR(p.footprint_width, 2 * d * 639.5 / fx, 1e-3);
  EXPECT_NEAR(p.footprint_length, 2 * d * 359.5 / fx, 1e-3);
  const double overlap = 0.5 * 0.1 * std::sqrt(2.0);
  EXPECT_NEAR(p.input.overlap, overlap, 1e-12);
  // A tag is seen whole when its centre is half a diagonal plus 2 px inside the footprint;
  // tag centres range over the room less half a tag at each wall.
  const double reach = 0.05 * std::sqrt(2.0) + 2 * d / fx;
  const double ux = p.footprint_width - 2 * reach, uy = p.footprint_length - 2 * reach;
  EXPECT_EQ(p.nx, static_cast<int>(std::ceil((5.9 - overlap) / (ux - overlap))));
  EXPECT_EQ(p.ny, static_cast<int>(std::ceil((3.9 - overlap) / (uy - overlap))));
  EXPECT_EQ(p.nx, 3);
  EXPECT_EQ(p.ny, 3);
  EXPECT_GE(p.overlap_x, overlap + 2 * reach - 1e-9);
  EXPECT_GE(p.overlap_y, overlap + 2 * reach - 1e-9);
  EXPECT_EQ(p.cameras.size(), 9u);
  EXPECT_NEAR(p.cameras.front().x, 0.05 + ux / 2, 1e-5);  // the outermost tags just fit
  EXPECT_NEAR(p.cameras.back().x, 6 - 0.05 - ux / 2, 1e-5);
  const double edge = 0.1 * fx / d;  // 43.5 px
  EXPECT_NEAR(p.worst_edge_px, edge, 0.01);
  EXPECT_NEAR(p.mean_edge_px, edge, 0.01);
  EXPECT_DOUBLE_EQ(p.covered_fraction, 1.0);
  EXPECT_DOUBLE_EQ(p.worst_probability, 1.0);
  EXPECT_NEAR(p.worst_error_m, 0.0002 - 0.0001 * (edge - 30) / 30, 1e-9);
  EXPECT_DOUBLE_EQ(p.total_cost, 900);
  EXPECT_DOUBLE_EQ(p.cost_per_m2, 900 / 24.0);
}

TEST(Planner, SmallerTagsFewerPixelsLowerPredictedDetection) {
  PlanInput in;
  in.camera = MakeCamera(geometry::LensModel::kPinhole, 1024, 576, 70);
  in.tag_size = 0.03;  // 0.03 * 731 / 2.1 = 10.4 px: barely detectable in the model
  EXPECT_THROW(MakePlan(in, Linear(), 0.1), std::exception) << "0.95 cannot be reached";
  in.min_probability = 0;
  const Plan p = MakePlan(in, Linear(), 0.1);
  EXPECT_NEAR(p.worst_edge_px, 0.03 * (512 / std::tan(35 * M_PI / 180)) / 2.1, 0.01);
  EXPECT_NEAR(p.worst_probability, (p.worst_edge_px - 10) / 20, 1e-9);
}

TEST(Planner, FisheyeSeesMoreFloorButFewerPixelsAtTheEdge) {
  PlanInput in;
  in.camera = MakeCamera(geometry::LensModel::kFisheye, 1280, 720, 120);
  in.min_probability = 0.5;  // the test model's 50 % is at 20 px; the lens gives 29 px at the centre
  const Plan p = MakePlan(in, Linear(), 0.1);
  PlanInput pin = in;
  pin.camera = MakeCamera(geometry::LensModel::kPinhole, 1280, 720, 70);
  pin.min_probability = 0.95;
  const Plan q = MakePlan(pin, Linear(), 0.1);
  EXPECT_GT(p.footprint_width, q.footprint_width);
  EXPECT_LT(p.cameras.size(), q.cameras.size());
  EXPECT_LT(p.worst_edge_px, p.mean_edge_px);  // compressed towards the image border
  EXPECT_LT(p.usable_width, p.footprint_width);
  // Every room point is covered with a detectable tag: the usable regions tile the room.
  EXPECT_DOUBLE_EQ(p.covered_fraction, 1.0);
  EXPECT_GE(p.worst_probability, 0.5);
}

TEST(Planner, DetectionModelInterpolatesAndTheBuiltInOneIsMonotone) {
  const auto m = Linear();
  EXPECT_DOUBLE_EQ(m.Probability(20), 0.5);
  EXPECT_DOUBLE_EQ(m.Probability(5), 0);
  EXPECT_DOUBLE_EQ(m.Probability(100), 1);
  const auto d = DefaultDetectionModel();
  ASSERT_GE(d.points.size(), 5u);
  EXPECT_LT(d.Probability(5), 0.5);
  EXPECT_GT(d.Probability(40), 0.95);
}

TEST(Planner, ACameraTooLowForTheOverlapIsAClearError) {
  PlanInput in;
  in.camera_height = 0.35;
  in.tag_height = 0.1;
  in.overlap = 0.5;
  in.camera = MakeCamera(geometry::LensModel::kPinhole, 640, 480, 40);
  EXPECT_THROW(MakePlan(in, Linear(), 0.1), std::exception);
}

}  // namespace
}  // namespace birdseye::plan
