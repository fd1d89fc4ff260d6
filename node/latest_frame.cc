#include "node/latest_frame.h"

namespace birdseye::node {

void LatestFrameSlot::Put(pipeline::Frame frame) {
  {
    std::lock_guard lock(mutex_);
    if (slot_) ++dropped_;
    slot_ = std::move(frame);
    ++put_;
  }
  cv_.notify_one();
}

std::optional<pipeline::Frame> LatestFrameSlot::Take(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return slot_.has_value() || closed_; });
  if (!slot_) return std::nullopt;
  std::optional<pipeline::Frame> out = std::move(slot_);
  slot_.reset();
  return out;
}

void LatestFrameSlot::Close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

uint64_t LatestFrameSlot::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

uint64_t LatestFrameSlot::put() const {
  std::lock_guard lock(mutex_);
  return put_;
}

}  // namespace birdseye::node
