#include "node/clock_estimator.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

namespace birdseye::node {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kPeriodNs = 50 * kMs;  // the default --ping-period, 0.05 s (node/aggregator_link.h)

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
  ClockEstimatorOptions options;
  options.window = 8;
  ClockEstimator c(options);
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
  EXPECT_EQ(c.used(), 2u);  // a quarter of 8
  EXPECT_EQ(c.steps(), 0u);
}

// One-way delays of 50 +- 20 ms (uniform), each direction on its own, and one segment in twenty
// retransmitted 200 ms later (5 % loss under TCP), at the default --ping-period: what
// tests/netfault_test makes with its proxy and BPF loss.
struct Jitter {
  std::mt19937_64 rng;
  bool gaussian = false;  // 50 ms mean, 10 ms sigma (+-20 ms is 2 sigma) instead of uniform
  int64_t OneWay() {
    int64_t d = gaussian ? static_cast<int64_t>(std::max(0.5, std::normal_distribution<double>(50, 10)(rng)) * kMs)
                         : std::uniform_int_distribution<int64_t>(30 * kMs, 70 * kMs)(rng);
    if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.05) d += 200 * kMs;
    return d;
  }
  Exchange Next(int64_t t1, int64_t offset_ns) {
    const int64_t up = OneWay(), down = OneWay();
    return Make(t1, offset_ns, up, std::uniform_int_distribution<int64_t>(20'000, 300'000)(rng), down);
  }
};

// Worst |error| after the window filled and the exchange count it took to stay within 2 ms.
struct Errors {
  double worst_ms = 0, mean_ms = 0;
  int settled_after = -1;  // exchanges from the first until the error stays <= 2 ms
};
Errors RunJitter(const ClockEstimatorOptions& options, bool gaussian, uint64_t seed, int exchanges) {
  const int64_t offset = 1'234'567'891;
  Jitter jitter{std::mt19937_64(seed), gaussian};
  ClockEstimator c(options);
  Errors e;
  int n = 0;
  for (int i = 0; i < exchanges; ++i) {
    EXPECT_TRUE(Add(&c, jitter.Next(1'780'000'000'000'000'000 + i * kPeriodNs, offset)));
    const double error_ms = std::abs(static_cast<double>(c.offset_ns() - offset)) / kMs;
    EXPECT_LE(error_ms * kMs, c.delay_ns() + 2.0) << "the least delay bounds the error";
    if (error_ms > 2.0) e.settled_after = -1;
    else if (e.settled_after < 0) e.settled_after = i + 1;
    if (i < options.window) continue;
    e.worst_ms = std::max(e.worst_ms, error_ms);
    e.mean_ms += error_ms;
    ++n;
  }
  e.mean_ms /= n;
  return e;
}

TEST(ClockEstimator, WithinTwoMillisecondsAtFiftyPlusMinusTwentyMillisecondsJitterEachWay) {
  // Five minutes of pings after the window (60 s) filled, three seeds, uniform and normal jitter.
  const ClockEstimatorOptions options;  // the defaults: 1200 exchanges, the least-delay quarter
  ClockEstimatorOptions before;         // the estimator before issue 12: least delay of 8
  before.window = 8;
  before.best_fraction = 0.125;
  for (const bool gaussian : {false, true}) {
    for (const uint64_t seed : {1u, 2u, 3u}) {
      const Errors now = RunJitter(options, gaussian, seed, options.window + 6000);
      const Errors old = RunJitter(before, gaussian, seed, options.window + 6000);
      std::printf("%s jitter, seed %d: |error| mean %.2f ms, worst %.2f ms, within 2 ms after %d exchanges (%.1f s); "
                  "least delay of 8: mean %.2f ms, worst %.2f ms\n",
                  gaussian ? "normal" : "uniform", static_cast<int>(seed), now.mean_ms, now.worst_ms, now.settled_after,
                  now.settled_after * kPeriodNs * 1e-9, old.mean_ms, old.worst_ms);
      // The bound (at the defaults, worst 0.68-1.19 ms over the six runs).
      EXPECT_LE(now.worst_ms, 2.0) << "seed " << seed;
      EXPECT_LT(now.mean_ms, 1.0) << "seed " << seed;
      EXPECT_GT(now.settled_after, 0);
      EXPECT_LE(now.settled_after, options.window) << "settled within the window";
      EXPECT_GT(old.worst_ms, 10.0) << "the old estimator was off by more (this test can fail)";
    }
  }
}

TEST(ClockEstimator, LeastDelayBeatsTheMeanUnderAsymmetricJitter) {
  // One-way delays: a 30 ms floor both ways plus queueing, 0..40 ms on the way up (the node's
  // link also carries its frames) and 0..10 ms on the way down. Any exchange's offset error is
  // (up - down) / 2. The mean of all offsets carries the queueing asymmetry, (20 - 5) / 2 =
  // 7.5 ms of bias; the least-delay quarter of the window much less.
  const int64_t offset = 42'000'000'017;
  const int64_t floor_ns = 30 * kMs;
  std::mt19937_64 rng(20261215);
  std::uniform_int_distribution<int64_t> up_queue(0, 40 * kMs), down_queue(0, 10 * kMs), hold(50'000, 500'000);
  ClockEstimatorOptions options;
  options.window = 240;
  ClockEstimator c(options);
  std::deque<int64_t> window_offsets;
  double estimate_error = 0, mean_error = 0, worst_error = 0;
  int n = 0;
  for (int i = 0; i < 1200; ++i) {
    const Exchange e = Make(i * kPeriodNs, offset, floor_ns + up_queue(rng), hold(rng), floor_ns + down_queue(rng));
    ASSERT_TRUE(Add(&c, e));
    window_offsets.push_back(((e.t2 - e.t1) + (e.t3 - e.t4)) / 2);
    if (window_offsets.size() > 240) window_offsets.pop_front();
    const double error = std::abs(static_cast<double>(c.offset_ns() - offset));
    ASSERT_LE(error, c.delay_ns() + 2.0) << "exchange " << i;
    if (window_offsets.size() < 240) continue;
    const double mean = std::accumulate(window_offsets.begin(), window_offsets.end(), 0.0) / 240;
    estimate_error += error;
    mean_error += std::abs(mean - offset);
    worst_error = std::max(worst_error, error);
    ++n;
  }
  estimate_error /= n;
  mean_error /= n;
  std::printf("asymmetric jitter: estimate mean |error| %.2f ms (worst %.2f ms), mean of offsets %.2f ms\n",
              estimate_error / kMs, worst_error / kMs, mean_error / kMs);
  EXPECT_LT(estimate_error, 1.5 * kMs);
  EXPECT_LT(worst_error, 3.0 * kMs);
  EXPECT_GT(mean_error, 6.0 * kMs);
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
  EXPECT_EQ(c.steps(), 0u);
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

TEST(ClockEstimator, AStepBeyondHalfTheRoundTripIsFollowedAfterThreeExchanges) {
  // On a LAN (0.2..0.6 ms each way) a 5 ms step, under the fault test's jitter a 250 ms one:
  // exchanges that exclude the old offset restart the window after step_confirm of them.
  for (const bool lan : {true, false}) {
    const int64_t before = 10 * kMs, after = before + (lan ? 5 : -250) * kMs;
    std::mt19937_64 rng(7);
    std::uniform_int_distribution<int64_t> lan_delay(200'000, 600'000);
    Jitter jitter{std::mt19937_64(8)};
    auto exchange = [&](int i, int64_t offset) {
      return lan ? Make(i * kPeriodNs, offset, lan_delay(rng), 50'000, lan_delay(rng)) : jitter.Next(i * kPeriodNs, offset);
    };
    ClockEstimator c;
    int i = 0;
    for (; i < 600; ++i) ASSERT_TRUE(Add(&c, exchange(i, before)));
    EXPECT_NEAR(c.offset_ns(), before, (lan ? 0.1 : 2.0) * kMs);
    int followed_after = -1;
    for (int k = 1; k <= 40; ++k, ++i) {
      ASSERT_TRUE(Add(&c, exchange(i, after)));
      const bool near = std::abs(c.offset_ns() - after) < (lan ? 0.3 : 20.0) * kMs;
      if (followed_after < 0 && near) followed_after = k;
      if (followed_after > 0) {
        EXPECT_TRUE(near) << "after " << k << (lan ? " (lan)" : " (jitter)");
      }
    }
    EXPECT_EQ(followed_after, 3) << (lan ? "lan" : "jitter");
    EXPECT_EQ(c.steps(), 1u);
    EXPECT_EQ(c.samples(), 40u);
  }
}

TEST(ClockEstimator, ASmallStepUnderJitterIsFollowedWithinTheWindow) {
  // 10 ms is well inside half the round trip (60..140 ms): no exchange contradicts the old
  // offset, so the new one takes over as the window turns over, by 60 s at the defaults.
  const ClockEstimatorOptions options;
  ClockEstimator c(options);
  Jitter jitter{std::mt19937_64(11)};
  const int64_t before = 0, after = 10 * kMs;
  int i = 0;
  for (; i < options.window; ++i) ASSERT_TRUE(Add(&c, jitter.Next(i * kPeriodNs, before)));
  int settled_after = -1;
  double worst_between = 0;
  for (int k = 1; k <= 2 * options.window; ++k, ++i) {
    ASSERT_TRUE(Add(&c, jitter.Next(i * kPeriodNs, after)));
    const double error = std::abs(static_cast<double>(c.offset_ns() - after));
    worst_between = std::max(worst_between, error);
    if (error > 2.0 * kMs) settled_after = -1;
    else if (settled_after < 0) settled_after = k;
  }
  std::printf("a 10 ms step under jitter: within 2 ms after %d exchanges (%.1f s at 20 Hz), never off by more than %.2f ms\n",
              settled_after, settled_after * kPeriodNs * 1e-9, worst_between / kMs);
  EXPECT_GT(settled_after, 0);
  EXPECT_LE(settled_after, options.window);
  EXPECT_LE(worst_between, 10.0 * kMs + 2.0 * kMs) << "in between, never beyond the step";
  EXPECT_EQ(c.steps(), 0u);
}

TEST(ClockEstimatorOptions, CheckNamesTheRange) {
  ClockEstimatorOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.window = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "--clock-window: expected 1..4096 exchanges, got 0");
  o = {};
  o.best_fraction = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "--clock-best: expected a fraction in (0, 1], got 0");
  o.best_fraction = std::nan("");
  EXPECT_FALSE(o.Check(&why));
  o = {};
  o.step_confirm = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "step_confirm: expected 1..64 exchanges, got 0");
}

}  // namespace
}  // namespace birdseye::node
