// The vision stages' option checks: each out-of-range field is refused with the flag or field
// named and the accepted range, and the defaults pass.
#include <cmath>

#include <gtest/gtest.h>

#include "core/pipeline/zone_pipeline.h"
#include "core/vision/corner_refiner.h"
#include "core/vision/registration.h"
#include "core/vision/tag_detector.h"
#include "core/vision/tag_mapper.h"

namespace birdseye::vision {
namespace {

template <typename Options, typename Edit>
std::string Why(Edit edit) {
  Options o;
  edit(o);
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  return why;
}

TEST(VisionOptions, DefaultsPass) {
  std::string why;
  EXPECT_TRUE(TagDetectorOptions().Check(&why)) << why;
  EXPECT_TRUE(CornerRefinerOptions().Check(&why)) << why;
  EXPECT_TRUE(MapperOptions().Check(&why)) << why;
  EXPECT_TRUE(RegistrationOptions().Check(&why)) << why;
  EXPECT_TRUE(pipeline::ZonePipelineOptions().Check(&why)) << why;
  EXPECT_TRUE(TagDetectorOptions().Check());  // why is optional
}

TEST(VisionOptions, EachFieldOutOfRangeIsNamedWithItsRange) {
  EXPECT_EQ(Why<TagDetectorOptions>([](auto& o) { o.decimate = 0.5; }), "--decimate: expected 1..16, got 0.5");
  EXPECT_EQ(Why<TagDetectorOptions>([](auto& o) { o.threads = 0; }), "--threads: expected 1..64, got 0");
  EXPECT_EQ(Why<TagDetectorOptions>([](auto& o) { o.blur_sigma = std::nan(""); }), "--blur: expected 0..10 px, got nan");
  EXPECT_EQ(Why<TagDetectorOptions>([](auto& o) { o.max_hamming = 3; }), "--max-hamming: expected 0..2 bits, got 3");
  EXPECT_EQ(Why<TagDetectorOptions>([](auto& o) { o.min_decision_margin = 1e300; }), "--min-margin: expected 0..255, got 1e+300");
  EXPECT_EQ(Why<CornerRefinerOptions>([](auto& o) { o.edge_margin = 0.5; }), "corner refiner edge_margin: expected [0, 0.5), got 0.5");
  EXPECT_EQ(Why<CornerRefinerOptions>([](auto& o) { o.iterations = 0; }), "corner refiner iterations: expected >= 1, got 0");
  EXPECT_EQ(Why<MapperOptions>([](auto& o) { o.corner_sigma_px = -0.1; }), "--corner-sigma: expected 0..10 px, got -0.1");
  EXPECT_EQ(Why<RegistrationOptions>([](auto& o) { o.min_tags = 0; }), "registration min_tags: expected >= 1, got 0");
  // The pipeline reports the first stage that fails.
  EXPECT_EQ(Why<pipeline::ZonePipelineOptions>([](auto& o) { o.mapper.corner_sigma_px = 20; }),
            "--corner-sigma: expected 0..10 px, got 20");
}

}  // namespace
}  // namespace birdseye::vision
