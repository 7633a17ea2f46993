// SPDX-License-Identifier: MIT
// Summary statistics of the benchmarks' per-fit numbers (fit_bench, the hard suite).
#pragma once

#include <algorithm>
#include <vector>

namespace bodyfit {

// The q-quantile (0..1) by nearest rank; 0 for no values.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

// The mean; 0 for no values.
inline double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

}  // namespace bodyfit
