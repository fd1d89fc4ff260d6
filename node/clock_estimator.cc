#include "node/clock_estimator.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace birdseye::node {

bool ClockEstimatorOptions::Check(std::string* why) const {
  if (window >= 1 && window <= 1024) return true;
  if (why) *why = "--clock-window: expected 1..1024 exchanges, got " + std::to_string(window);
  return false;
}

ClockEstimator::ClockEstimator(const ClockEstimatorOptions& options) : options_(options) {
  if (!options_.Check()) std::abort();
}

bool ClockEstimator::Add(int64_t t1, int64_t t2, int64_t t3, int64_t t4) {
  if (t4 < t1 || t3 < t2) return false;
  Sample s;
  s.delay_ns = (t4 - t1) - (t3 - t2);
  if (s.delay_ns < 0) return false;
  s.offset_ns = ((t2 - t1) + (t3 - t4)) / 2;
  samples_.push_back(s);
  while (samples_.size() > static_cast<size_t>(options_.window)) samples_.pop_front();
  // The oldest of equal delays wins so that the estimate does not flicker between equals.
  best_ = *std::min_element(samples_.begin(), samples_.end(),
                            [](const Sample& a, const Sample& b) { return a.delay_ns < b.delay_ns; });
  double sum_sq = 0;
  for (const Sample& x : samples_) {
    const double d = static_cast<double>(x.offset_ns - best_.offset_ns);
    sum_sq += d * d;
  }
  jitter_ns_ = static_cast<int64_t>(std::llround(std::sqrt(sum_sq / samples_.size())));
  return true;
}

}  // namespace birdseye::node
