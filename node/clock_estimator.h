#pragma once
// The node's estimate of the aggregator's clock from ping exchanges, NTP's way: each exchange
// gives an offset ((t2 - t1) + (t3 - t4)) / 2 and a round-trip delay (t4 - t1) - (t3 - t2), and
// its offset error is half the difference of its two one-way delays, so the true offset lies in
// [offset - delay / 2, offset + delay / 2] (one-way delays are never negative). Queueing only
// ever adds delay, so the exchanges with the least delay carry the least error: of the last
// `window` exchanges the `best_fraction` with the least delay are kept, those farther than 3
// robust sigmas (MAD) from their median dropped, and their offsets averaged; the mean is then
// clamped into the intersection of every window exchange's interval, so that the error never
// exceeds the least delay (the least-delay exchange's interval holds both). Averaging many
// exchanges removes per-direction jitter that one exchange cannot: with 50 +- 20 ms each way
// (independent) the least-delay exchange of 8 is off by up to ~19 ms, the default window's
// (1200 exchanges, 60 s at 20 pings a second) estimate by < 1.2 ms (clock_estimator_test).
// A clock step (chrony stepping, or slewing faster than the window follows) shows as exchanges
// whose interval excludes the estimate by more than step_tolerance_ns: after step_confirm such
// exchanges in a row the window restarts from them. Steps smaller than half the round trip do
// not show that way and are followed as the window turns over (within `window` exchanges).
// Pure: no clock, no I/O; the link feeds it its timestamps.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>

namespace birdseye::node {

struct ClockEstimatorOptions {
  int window = 1200;                    // --clock-window: exchanges kept (1..4096; 60 s at --ping-period 0.05)
  double best_fraction = 0.25;          // --clock-best: fraction of the window, least delay first, averaged ((0, 1])
  int64_t step_tolerance_ns = 1'000'000;  // an exchange contradicts the estimate when it excludes it by more, ns (0..1 s)
  int step_confirm = 3;                 // contradicting exchanges in a row that restart the window (1..64)

  // False with the option and its accepted range in *why.
  bool Check(std::string* why = nullptr) const;
};

// Not thread-safe: one owner feeds it and reads it (the link's clock thread).
class ClockEstimator {
 public:
  // Aborts on options that fail Check(): callers check them at start-up.
  explicit ClockEstimator(const ClockEstimatorOptions& options = {});

  // One exchange, ns: t1 node send, t2 aggregator receive, t3 aggregator send (aggregator's
  // clock), t4 node receive (node's clock). Returns false and ignores the exchange when it is
  // inconsistent (t4 < t1, t3 < t2, or a negative round-trip delay).
  bool Add(int64_t t1_node_ns, int64_t t2_aggregator_ns, int64_t t3_aggregator_ns, int64_t t4_node_ns);

  // True once an exchange has been accepted.
  bool known() const { return !samples_.empty(); }
  // Aggregator clock minus node clock, ns: the window's estimate (0 if none).
  int64_t offset_ns() const { return offset_ns_; }
  // The least round-trip delay in the window, ns: the offset's error is at most this.
  int64_t delay_ns() const { return delay_ns_; }
  // Root mean square of the window's offsets about offset_ns(), ns (NTP's jitter; 0 if none).
  int64_t jitter_ns() const { return jitter_ns_; }
  // Exchanges in the window.
  size_t samples() const { return samples_.size(); }
  // Exchanges averaged into the estimate (after the outliers were dropped).
  size_t used() const { return used_; }
  // Times the window restarted on a clock step.
  uint64_t steps() const { return steps_; }

 private:
  struct Sample {
    int64_t delay_ns = 0, offset_ns = 0;
  };
  void Estimate();
  ClockEstimatorOptions options_;
  std::deque<Sample> samples_;  // newest last
  int64_t offset_ns_ = 0, delay_ns_ = 0, jitter_ns_ = 0;
  size_t used_ = 0;
  int contradictions_ = 0;  // consecutive exchanges whose interval excludes the estimate
  uint64_t steps_ = 0;
};

}  // namespace birdseye::node
