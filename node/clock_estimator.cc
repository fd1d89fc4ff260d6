#include "node/clock_estimator.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include "core/util/config_error.h"
#include "core/util/logging.h"

namespace birdseye::node {

bool ClockEstimatorOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (window < 1 || window > 4096) return fail("--clock-window: expected 1..4096 exchanges, got " + std::to_string(window));
  if (!(best_fraction > 0 && best_fraction <= 1)) {
    return fail("--clock-best: expected a fraction in (0, 1], got " + fmt::format("{}", best_fraction));
  }
  if (step_tolerance_ns < 0 || step_tolerance_ns > 1'000'000'000) {
    return fail("step_tolerance_ns: expected 0..1e9 ns, got " + std::to_string(step_tolerance_ns));
  }
  if (step_confirm < 1 || step_confirm > 64) return fail("step_confirm: expected 1..64 exchanges, got " + std::to_string(step_confirm));
  return true;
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
  // The true offset is within delay / 2 of this exchange's: one that excludes the estimate by
  // more than the tolerance says the clock moved (or the estimate is off by that much).
  const bool contradicts = !samples_.empty() && std::abs(s.offset_ns - offset_ns_) > s.delay_ns / 2 + options_.step_tolerance_ns;
  contradictions_ = contradicts ? contradictions_ + 1 : 0;
  samples_.push_back(s);
  if (contradictions_ >= options_.step_confirm) {
    // A step: only the exchanges after it describe the clock now.
    samples_.erase(samples_.begin(), samples_.end() - contradictions_);
    contradictions_ = 0;
    ++steps_;
  }
  while (samples_.size() > static_cast<size_t>(options_.window)) samples_.pop_front();
  Estimate();
  return true;
}

void ClockEstimator::Estimate() {
  // The least-delay fraction of the window (in no particular order).
  std::vector<Sample> best(samples_.begin(), samples_.end());
  const size_t k = std::clamp<size_t>(static_cast<size_t>(std::ceil(options_.best_fraction * best.size() - 1e-9)), 1, best.size());
  const auto by_delay = [](const Sample& a, const Sample& b) { return a.delay_ns < b.delay_ns; };
  std::nth_element(best.begin(), best.begin() + (k - 1), best.end(), by_delay);
  best.resize(k);
  delay_ns_ = std::min_element(best.begin(), best.end(), by_delay)->delay_ns;
  // Offsets relative to their median (no overflow for wall-clock sized offsets), outliers by MAD dropped.
  std::vector<int64_t> offsets;
  offsets.reserve(k);
  for (const Sample& x : best) offsets.push_back(x.offset_ns);
  std::nth_element(offsets.begin(), offsets.begin() + k / 2, offsets.end());
  const int64_t median = offsets[k / 2];
  std::vector<int64_t> deviations;
  deviations.reserve(k);
  for (int64_t o : offsets) deviations.push_back(std::abs(o - median));
  std::nth_element(deviations.begin(), deviations.begin() + k / 2, deviations.end());
  const double limit = 3 * 1.4826 * static_cast<double>(deviations[k / 2]);
  double sum = 0;
  used_ = 0;
  for (int64_t o : offsets) {
    if (std::abs(static_cast<double>(o - median)) > limit && limit > 0) continue;
    sum += static_cast<double>(o - median);
    ++used_;
  }
  int64_t estimate = median + static_cast<int64_t>(std::llround(sum / static_cast<double>(used_)));
  // Every exchange bounds the true offset; the mean is pulled into their common interval (when
  // it is not empty: a step not yet confirmed can make it so).
  int64_t low = std::numeric_limits<int64_t>::min(), high = std::numeric_limits<int64_t>::max();
  for (const Sample& x : samples_) {
    // +-1 ns: the offsets and halves are rounded to whole ns.
    low = std::max(low, x.offset_ns - x.delay_ns / 2 - 1);
    high = std::min(high, x.offset_ns + x.delay_ns / 2 + 1);
  }
  if (low <= high) estimate = std::clamp(estimate, low, high);
  offset_ns_ = estimate;
  double sum_sq = 0;
  for (const Sample& x : samples_) {
    const double d = static_cast<double>(x.offset_ns - offset_ns_);
    sum_sq += d * d;
  }
  jitter_ns_ = static_cast<int64_t>(std::llround(std::sqrt(sum_sq / static_cast<double>(samples_.size()))));
}

}  // namespace birdseye::node
