#include "core/util/rate_limiter.h"

namespace birdseye::util {

bool RateLimiter::Allow(int64_t now_ns) {
  ++count_;
  if (!logged_once_ || now_ns - last_ns_ >= interval_ns_) {
    logged_once_ = true;
    last_ns_ = now_ns;
    suppressed_ = 0;
    return true;
  }
  ++suppressed_;
  return false;
}

}  // namespace birdseye::util
