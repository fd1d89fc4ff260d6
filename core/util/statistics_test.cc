#include "core/util/statistics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace birdseye::util {
namespace {

TEST(Percentile, NearestRankBelowOnTheSortedValues) {
  // 0..100 shuffled: the q-quantile of 101 values is exactly 100 q.
  std::vector<double> v;
  for (int i = 0; i <= 100; ++i) v.push_back((i * 37) % 101);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.95), 95);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.0), 0);
  EXPECT_DOUBLE_EQ(Percentile(v, 1.0), 100);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.5), 50);
  // 10 values: floor(0.95 * 9) = 8, the ninth smallest; never interpolated.
  EXPECT_DOUBLE_EQ(Percentile({10, 1, 9, 2, 8, 3, 7, 4, 6, 5}, 0.95), 9);
  EXPECT_DOUBLE_EQ(Percentile({}, 0.95), 0);
  EXPECT_DOUBLE_EQ(Percentile({3, 1}, 7.0), 3);  // q clamped to [0, 1]
}

TEST(Summarise, KnownSample) {
  const Summary s = Summarise({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5);
  EXPECT_DOUBLE_EQ(s.std, 2);  // the textbook population example
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt((4 + 16 * 3 + 25 * 2 + 49 + 81) / 8.0));
  EXPECT_DOUBLE_EQ(s.median, 4.5);
  EXPECT_DOUBLE_EQ(s.min, 2);
  EXPECT_DOUBLE_EQ(s.max, 9);
  EXPECT_DOUBLE_EQ(s.p95, 7);  // floor(0.95 * 7) = 6
  EXPECT_EQ(Summarise({}).n, 0u);
  EXPECT_DOUBLE_EQ(Summarise({3}).median, 3);
}

}  // namespace
}  // namespace birdseye::util
