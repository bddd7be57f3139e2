#pragma once
/// Order statistics for benchmark figures.

#include <algorithm>
#include <vector>

namespace g2p {

/// The q-quantile (q in [0, 1]) of `v` by the nearest rank of a sorted copy; 0 when empty.
/// Percentile(v, 0.5) is the median, Percentile(v, 1.0) the maximum.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  return v[std::min(v.size() - 1, static_cast<size_t>(pos + 0.5))];
}

}  // namespace g2p
