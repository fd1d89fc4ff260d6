#pragma once
// The node's estimate of the aggregator's clock from ping exchanges, NTP's way: each exchange
// gives an offset ((t2 - t1) + (t3 - t4)) / 2 and a round-trip delay (t4 - t1) - (t3 - t2); of
// the last `window` exchanges the one with the least delay wins, because its offset error is at
// most half of its delay minus the two one-way floor delays (|error| <= (delay - 2 d_min) / 2),
// and queueing only ever adds delay. Pure: no clock, no I/O; the link feeds it its timestamps.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>

namespace birdseye::node {

struct ClockEstimatorOptions {
  int window = 8;  // --clock-window: exchanges kept; the least-delay one among them is the estimate (1..1024)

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
  // Aggregator clock minus node clock, ns, of the least-delay exchange in the window (0 if none).
  int64_t offset_ns() const { return best_.offset_ns; }
  // Round-trip delay of that exchange, ns: the bound on the offset's error is half of it.
  int64_t delay_ns() const { return best_.delay_ns; }
  // Root mean square of the window's offsets about offset_ns(), ns (NTP's jitter; 0 if none).
  int64_t jitter_ns() const { return jitter_ns_; }
  // Exchanges in the window.
  size_t samples() const { return samples_.size(); }

 private:
  struct Sample {
    int64_t delay_ns = 0, offset_ns = 0;
  };
  ClockEstimatorOptions options_;
  std::deque<Sample> samples_;  // newest last
  Sample best_;
  int64_t jitter_ns_ = 0;
};

}  // namespace birdseye::node
