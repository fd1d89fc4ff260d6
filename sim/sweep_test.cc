#include "sim/sweep.h"

#include <gtest/gtest.h>

namespace birdseye::sim {
namespace {

// A small sweep whose answers follow from geometry: from 2.2 m with a 70 degree lens a 640 px
// wide image has about 4.8 mm per pixel, so a 3 cm tag spans ~6 px (8 cells of tag36h11: under a
// pixel each, undecodable) while a 16 cm tag spans ~33 px (always decoded).
TEST(Sweep, DetectionFollowsPixelsPerTagAndErrorsStaySmall) {
  SweepOptions o;
  o.resolutions = {{640, 360}, {1280, 720}};
  o.tag_sizes = {0.16, 0.03};
  o.error_tag_size = 0.16;
  o.frames = 2;
  o.robots = 4;
  o.pipeline.detector.decimate = 1;
  std::string why;
  ASSERT_TRUE(o.Check(&why)) << why;
  int calls = 0;
  const auto r = RunSweep(o, [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 4);
    EXPECT_EQ(done, calls);
  });
  ASSERT_EQ(r.cells.size(), 4u);
  const auto* big_low = r.Find(640, 360, 0.16);
  const auto* small_low = r.Find(640, 360, 0.03);
  const auto* big_high = r.Find(1280, 720, 0.16);
  const auto* small_high = r.Find(1280, 720, 0.03);
  ASSERT_TRUE(big_low && small_low && big_high && small_high);
  EXPECT_GE(big_low->trials, 4);
  EXPECT_EQ(big_low->Probability(), 1.0);
  EXPECT_EQ(big_high->Probability(), 1.0);
  EXPECT_EQ(small_low->Probability(), 0.0);
  EXPECT_GE(small_high->Probability(), small_low->Probability());
  // Pixels per edge scale with the resolution.
  EXPECT_NEAR(big_high->mean_edge_px / big_low->mean_edge_px, 2.0, 0.05);
  EXPECT_NEAR(big_low->mean_edge_px, 0.16 / (2 * 2.2 * std::tan(35 * M_PI / 180) / 640), 8.0);
  EXPECT_LT(big_high->mean_error, 0.001);
  EXPECT_LT(big_low->mean_error, 0.002);
  // The edge model: bins below ~8 px never detect, bins above 25 px always do.
  for (const auto& b : BinByEdge(r.trials, 2.0)) {
    if (b.edge_px < 8) EXPECT_EQ(b.detected, 0) << b.edge_px;
    if (b.edge_px > 25) EXPECT_EQ(b.detected, b.trials) << b.edge_px;
  }
  const std::string md = SweepMarkdown(r);
  EXPECT_NE(md.find("| 1280x720 |"), std::string::npos) << md;
  EXPECT_NE(md.find("0.0155"), std::string::npos) << "the published y error of 1280x720 is printed beside ours";
}

TEST(Sweep, PublishedTablesAreTheFiguresOfThePaper) {
  EXPECT_EQ(PublishedDetection(1280, 720, 0.055), 0.45);
  EXPECT_EQ(PublishedDetection(1024, 576, 0.13), 0.8);
  EXPECT_EQ(PublishedDetection(3840, 2160, 0.16), 1.0);
  EXPECT_EQ(PublishedDetection(640, 480, 0.16), -1);
  EXPECT_EQ(PublishedErrorY(1920, 1080), 0.0149);
  EXPECT_EQ(PublishedErrorX(1024, 576), 0.0045);
}

}  // namespace
}  // namespace birdseye::sim
