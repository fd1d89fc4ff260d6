#pragma once
// The wall clock, read in one place. Stages never call it: they take the time as an argument
// (Feed(frame, now) / Tick(now)), so tests, replay and simulation drive the same code; only the
// process loops at the edges read it.
#include <chrono>
#include <cstdint>

namespace birdseye::util {

// System (wall) clock, ns since the Unix epoch: the clock nodes and the aggregator stamp
// messages with and compare through clock pings.
inline int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Monotonic clock, ns since an arbitrary start: for durations and rates only.
inline int64_t MonotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace birdseye::util
