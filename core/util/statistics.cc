#include "core/util/statistics.h"

#include <algorithm>
#include <cmath>

namespace birdseye::util {

namespace {
double RankBelow(const std::vector<double>& sorted, double q) {
  q = std::clamp(q, 0.0, 1.0);
  return sorted[static_cast<size_t>(q * (sorted.size() - 1))];
}
}  // namespace

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return RankBelow(v, q);
}

Summary Summarise(std::vector<double> v) {
  Summary s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0, sq = 0;
  for (double x : v) {
    sum += x;
    sq += x * x;
  }
  s.mean = sum / v.size();
  s.rmse = std::sqrt(sq / v.size());
  s.std = std::sqrt(std::max(0.0, sq / v.size() - s.mean * s.mean));
  s.min = v.front();
  s.max = v.back();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.p95 = RankBelow(v, 0.95);
  return s;
}

}  // namespace birdseye::util
