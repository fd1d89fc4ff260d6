#pragma once
// A live source that survives its camera: when the inner source (camera:, gst:) ends, fails or
// delivers nothing for `after_s`, it is closed and opened again after a back-off delay that starts
// at `backoff_s` and doubles up to `backoff_max_s` for as long as the outage lasts (a reopened
// source that again fails or stays silent counts as a failed attempt). Frames resuming reset the
// delay. The node keeps running throughout: Next() returns kIdle while there is no source, and
// health() reports the outage for NodeStatus (CAMERA_STATE_REOPENING, source_reopens,
// source_error). One warning is logged per outage, one info line when frames resume.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "node/source.h"

namespace birdseye::node {

struct ReopenOptions {
  double after_s = 5;         // reopen_after: no frame for this long counts as a failure, s (0.1..3600)
  double backoff_s = 0.5;     // backoff: delay before the first reopen attempt of an outage, s (0.01..3600)
  double backoff_max_s = 30;  // backoff_max: the doubling delay stops growing here, s (backoff..3600)
  double idle_s = 0.5;        // longest Next() waits before returning kIdle while there is no source, s (0.001..10)

  // False with the parameter as typed (reopen_after=, backoff=, backoff_max=) and its range in *why.
  bool Check(std::string* why = nullptr) const;
};

// The delay before reopen attempt `attempt` (1: the first of an outage): backoff_s * 2^(attempt-1),
// at most backoff_max_s; s. Pure.
double BackoffDelayS(const ReopenOptions& options, int attempt);

// Opens the inner source; throws (any std::exception, its what() kept as the error) when it cannot.
using SourceOpener = std::function<std::unique_ptr<FrameSource>()>;

// The clock and the sleep of a ReopeningSource; util::MonotonicNs and std::this_thread::sleep_for
// by default, a fake pair in tests.
struct ReopenClock {
  std::function<int64_t()> now_ns;                // monotonic ns
  std::function<void(int64_t ns)> sleep_ns;       // blocks for ns
  // The real monotonic clock and sleep.
  static ReopenClock Real();
};

// Wraps an already opened live source (`inner`, not null); `open` makes a fresh one for each
// reopen. Frames are renumbered (seq without gaps across reopens); dropped() sums every inner
// source's. Not thread-safe: one reader. std::invalid_argument with Check()'s reason when the
// options fail it.
class ReopeningSource : public FrameSource {
 public:
  ReopeningSource(std::unique_ptr<FrameSource> inner, SourceOpener open, const ReopenOptions& options, ReopenClock clock = ReopenClock::Real());

  SourceResult Next() override;
  bool live() const override { return true; }
  uint64_t dropped() const override;
  SourceHealth health() const override;
  std::string Describe() const override;

 private:
  // Closes the inner source after `why` and schedules the next attempt.
  void Fail(const std::string& why, int64_t now_ns);

  std::unique_ptr<FrameSource> inner_;
  SourceOpener open_;
  ReopenOptions options_;
  ReopenClock clock_;
  std::string description_;
  int64_t last_frame_ns_ = 0;   // monotonic ns of the last frame (or of the open)
  int64_t next_attempt_ns_ = 0; // monotonic ns of the next reopen attempt
  int64_t outage_start_ns_ = 0;
  int attempt_ = 0;             // failed attempts in this outage (0: none)
  bool reopening_ = false;
  uint64_t reopens_ = 0, seq_ = 0, dropped_closed_ = 0;
  std::string error_;
};

}  // namespace birdseye::node
