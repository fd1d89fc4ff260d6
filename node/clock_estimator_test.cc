#include "node/clock_estimator.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

namespace birdseye::node {
namespace {

constexpr int64_t kMs = 1'000'000;

// One synthetic exchange: the node sends at t1 (node clock), the ping takes `up_ns` to arrive,
// the aggregator answers after `hold_ns`, the reply takes `down_ns`; aggregator = node + offset.
struct Exchange {
  int64_t t1, t2, t3, t4;
};
Exchange Make(int64_t t1, int64_t offset_ns, int64_t up_ns, int64_t hold_ns, int64_t down_ns) {
  Exchange e;
  e.t1 = t1;
  e.t2 = t1 + up_ns + offset_ns;
  e.t3 = e.t2 + hold_ns;
  e.t4 = e.t3 - offset_ns + down_ns;
  return e;
}
bool Add(ClockEstimator* c, const Exchange& e) { return c->Add(e.t1, e.t2, e.t3, e.t4); }

TEST(ClockEstimator, UnknownUntilTheFirstExchange) {
  ClockEstimator c;
  EXPECT_FALSE(c.known());
  EXPECT_EQ(c.offset_ns(), 0);
  EXPECT_EQ(c.samples(), 0u);
}

TEST(ClockEstimator, ExactWithSymmetricDelays) {
  // Wall-clock sized times, an offset of -3.7 s, and different symmetric delays per exchange.
  const int64_t offset = -3'700'123'457;
  ClockEstimator c;
  const int64_t t0 = 1'780'000'000'000'000'000;
  for (int i = 0; i < 20; ++i) {
    const int64_t one_way = (1 + i % 5) * 3 * kMs + 17 * i;
    ASSERT_TRUE(Add(&c, Make(t0 + i * 1'000 * kMs, offset, one_way, 250'000, one_way)));
    ASSERT_TRUE(c.known());
    EXPECT_EQ(c.offset_ns(), offset);
    EXPECT_EQ(c.jitter_ns(), 0);
  }
  // The least delay of the last 8 (i = 12..19): one_way = 3 ms at i = 15, twice that round trip.
  EXPECT_EQ(c.delay_ns(), 2 * (3 * kMs + 17 * 15));
  EXPECT_EQ(c.samples(), 8u);
}

TEST(ClockEstimator, LeastDelayBeatsTheMeanUnderAsymmetricJitter) {
  // One-way delays: a 30 ms floor both ways plus queueing, 0..40 ms on the way up (the node's
  // link also carries its frames: 50 +- 20 ms) and 0..10 ms on the way down. Any exchange's
  // offset error is (up - down) / 2, so |error| <= (delay - 2 * 30 ms) / 2: the least-delay
  // exchange carries the tightest such bound, and the estimator must always honour it. The mean
  // of the window's offsets carries the queueing asymmetry, (20 - 5) / 2 = 7.5 ms of bias; the
  // least delay of 8 round trips is ~8 ms above the floor, so its error is ~2 ms on average.
  const int64_t offset = 42'000'000'017;
  const int64_t floor_ns = 30 * kMs;
  std::mt19937_64 rng(20261215);
  std::uniform_int_distribution<int64_t> up_queue(0, 40 * kMs), down_queue(0, 10 * kMs), hold(50'000, 500'000);
  ClockEstimator c;
  std::deque<int64_t> window_offsets;
  double least_delay_error = 0, mean_error = 0, worst_error = 0;
  int n = 0;
  for (int i = 0; i < 400; ++i) {
    const Exchange e = Make(i * 1'000 * kMs, offset, floor_ns + up_queue(rng), hold(rng), floor_ns + down_queue(rng));
    ASSERT_TRUE(Add(&c, e));
    window_offsets.push_back(((e.t2 - e.t1) + (e.t3 - e.t4)) / 2);
    if (window_offsets.size() > 8) window_offsets.pop_front();
    const double error = std::abs(static_cast<double>(c.offset_ns() - offset));
    ASSERT_LE(error, (c.delay_ns() - 2 * floor_ns) / 2.0 + 1) << "exchange " << i;
    if (window_offsets.size() < 8) continue;
    const double mean = std::accumulate(window_offsets.begin(), window_offsets.end(), 0.0) / 8;
    least_delay_error += error;
    mean_error += std::abs(mean - offset);
    worst_error = std::max(worst_error, error);
    ++n;
  }
  least_delay_error /= n;
  mean_error /= n;
  std::printf("asymmetric jitter: least-delay mean |error| %.2f ms (worst %.2f ms), mean of offsets %.2f ms\n",
              least_delay_error / kMs, worst_error / kMs, mean_error / kMs);
  EXPECT_LT(least_delay_error, 3.0 * kMs);
  EXPECT_LT(worst_error, 20.0 * kMs);  // (40 + 10) / 2 would be the worst of any single exchange
  EXPECT_GT(mean_error, 6.0 * kMs);
  EXPECT_LT(2 * least_delay_error, mean_error);
  EXPECT_GT(c.jitter_ns(), 0);
}

TEST(ClockEstimator, AnOutlierWithAHugeDelayNeverWins) {
  const int64_t offset = 5 * kMs;
  ClockEstimator c;
  // First in an empty window it is all there is ...
  ASSERT_TRUE(Add(&c, Make(0, offset, 2'000 * kMs, 0, 10 * kMs)));
  EXPECT_EQ(c.offset_ns(), offset + 995 * kMs);
  // ... but the first ordinary exchange replaces it,
  ASSERT_TRUE(Add(&c, Make(1'000 * kMs, offset, 2 * kMs, 0, 2 * kMs)));
  EXPECT_EQ(c.offset_ns(), offset);
  // and later ones, however many, never win against ordinary exchanges.
  for (int i = 2; i < 30; ++i) {
    const bool outlier = i % 3 == 0;
    ASSERT_TRUE(Add(&c, Make(i * 1'000 * kMs, offset, outlier ? 3'000 * kMs : 2 * kMs + i, 0, 2 * kMs + i)));
    EXPECT_EQ(c.offset_ns(), offset) << "exchange " << i;
    EXPECT_LT(c.delay_ns(), 100 * kMs);
  }
}

TEST(ClockEstimator, InconsistentExchangesAreIgnored) {
  ClockEstimator c;
  ASSERT_TRUE(Add(&c, Make(0, 7 * kMs, kMs, 0, kMs)));
  EXPECT_FALSE(c.Add(100, 0, 0, 50));       // the reply before the ping
  EXPECT_FALSE(c.Add(0, 100, 50, 200));     // the aggregator answered before it received
  EXPECT_FALSE(c.Add(0, 0, 1'000, 10));     // held longer than the round trip
  EXPECT_EQ(c.samples(), 1u);
  EXPECT_EQ(c.offset_ns(), 7 * kMs);
}

TEST(ClockEstimator, AClockStepIsFollowedWithinTheWindow) {
  // Before the step the exchanges are fast (1 ms each way), after it slower (4 ms): the old
  // offset keeps winning while any of its exchanges is in the window, never longer.
  ClockEstimatorOptions options;
  options.window = 8;
  ClockEstimator c(options);
  const int64_t before = 10 * kMs, after = -250 * kMs;
  int i = 0;
  for (; i < 20; ++i) ASSERT_TRUE(Add(&c, Make(i * 1'000 * kMs, before, kMs, 0, kMs)));
  EXPECT_EQ(c.offset_ns(), before);
  int followed_after = -1;
  for (int k = 1; k <= 20; ++k, ++i) {
    ASSERT_TRUE(Add(&c, Make(i * 1'000 * kMs, after, 4 * kMs, 0, 4 * kMs)));
    if (followed_after < 0 && c.offset_ns() == after) followed_after = k;
    if (followed_after > 0) EXPECT_EQ(c.offset_ns(), after) << "after " << k;
  }
  EXPECT_EQ(followed_after, options.window);
}

TEST(ClockEstimatorOptions, CheckNamesTheRange) {
  ClockEstimatorOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.window = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "--clock-window: expected 1..1024 exchanges, got 0");
}

}  // namespace
}  // namespace birdseye::node
