#pragma once
// The latest-frame policy of live sources: a capture thread Put()s every frame it grabs, the
// pipeline Take()s the newest one. A frame overwritten before it was taken is dropped and
// counted, so the pipeline never works on stale frames and never queues them.
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>

#include "core/pipeline/zone_pipeline.h"

namespace birdseye::node {

// Thread-safe: one producer, one consumer.
class LatestFrameSlot {
 public:
  // Stores the frame, replacing (and counting as dropped) one not yet taken.
  void Put(pipeline::Frame frame);
  // The newest frame not yet taken; waits up to timeout; nullopt on timeout or after Close().
  std::optional<pipeline::Frame> Take(std::chrono::milliseconds timeout);
  // Wakes the consumer; later Take() calls return what is left, then nullopt.
  void Close();
  uint64_t dropped() const;
  uint64_t put() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<pipeline::Frame> slot_;
  bool closed_ = false;
  uint64_t dropped_ = 0;
  uint64_t put_ = 0;
};

}  // namespace birdseye::node
