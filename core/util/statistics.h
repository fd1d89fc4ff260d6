#pragma once
// Summary statistics of a sample, computed in one place for every tool and test that reports
// errors (mean, RMSE, percentiles). Plain functions on values; units are the caller's.
#include <cstddef>
#include <vector>

namespace birdseye::util {

struct Summary {
  size_t n = 0;
  double mean = 0, rmse = 0;
  double std = 0;  // population standard deviation (divides by n)
  double min = 0, median = 0, p95 = 0, max = 0;
};

// The q-quantile (0 <= q <= 1) of v by nearest rank below: sorted[floor(q * (n - 1))], so q = 0
// is the minimum, q = 1 the maximum and no value is invented between samples. 0 when v is empty.
double Percentile(std::vector<double> v, double q);

// Every field of Summary; the median of an even count is the mean of the two middle values.
// All zero when v is empty.
Summary Summarise(std::vector<double> v);

}  // namespace birdseye::util
