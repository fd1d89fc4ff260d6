#include "core/util/rate_limiter.h"

#include <gtest/gtest.h>

namespace birdseye::util {
namespace {

TEST(RateLimiter, AllowsFirstThenOnePerInterval) {
  RateLimiter limiter(100);
  EXPECT_TRUE(limiter.Allow(0));
  EXPECT_FALSE(limiter.Allow(50));
  EXPECT_FALSE(limiter.Allow(99));
  EXPECT_EQ(limiter.suppressed(), 2u);
  EXPECT_TRUE(limiter.Allow(100));
  EXPECT_EQ(limiter.count(), 4u);
  EXPECT_EQ(limiter.suppressed(), 0u);
}

TEST(RateLimiter, NegativeAndLargeTimesKeepTheInterval) {
  // Any monotonic clock: the first event is allowed whatever its time, even before zero.
  RateLimiter limiter(1'000'000'000);
  EXPECT_TRUE(limiter.Allow(-5'000'000'000));
  EXPECT_FALSE(limiter.Allow(-4'500'000'000));
  EXPECT_TRUE(limiter.Allow(-4'000'000'000));
  EXPECT_TRUE(limiter.Allow(9'000'000'000'000'000'000));
  EXPECT_EQ(limiter.count(), 4u);
}

}  // namespace
}  // namespace birdseye::util
