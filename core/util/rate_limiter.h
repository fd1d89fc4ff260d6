#pragma once
// Counts events and says when one may be logged: the first, then at most one per interval. Used
// so that malformed input at run time is counted and logged at a limited rate.
#include <cstdint>

namespace birdseye::util {

// Not thread-safe; one per stage.
class RateLimiter {
 public:
  // interval_ns: least time between two allowed logs, nanoseconds.
  explicit RateLimiter(int64_t interval_ns = 1'000'000'000) : interval_ns_(interval_ns) {}
  // Counts one event at now_ns (any monotonic clock) and returns true when it may be logged.
  bool Allow(int64_t now_ns);
  // Events counted since construction.
  uint64_t count() const { return count_; }
  // Events not logged since the last allowed one.
  uint64_t suppressed() const { return suppressed_; }

 private:
  int64_t interval_ns_;
  int64_t last_ns_ = 0;
  bool logged_once_ = false;
  uint64_t count_ = 0;
  uint64_t suppressed_ = 0;
};

}  // namespace birdseye::util
