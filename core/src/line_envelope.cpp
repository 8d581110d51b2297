#include "syntune/core/line_envelope.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace syntune {

std::vector<std::size_t> line_envelope(std::span<const double> values, std::size_t buckets) {
  const std::size_t n = values.size();
  std::vector<std::size_t> keep;
  if (buckets == 0 || n <= 4 * buckets) {
    keep.resize(n);
    std::iota(keep.begin(), keep.end(), std::size_t{0});
    return keep;
  }
  keep.reserve(4 * buckets);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t first = b * n / buckets, end = (b + 1) * n / buckets;  // n > buckets
    std::size_t lo = first, hi = first;
    for (std::size_t i = first + 1; i < end; ++i) {
      if (std::isnan(values[i])) continue;
      if (std::isnan(values[lo]) || values[i] < values[lo]) lo = i;
      if (std::isnan(values[hi]) || values[i] > values[hi]) hi = i;
    }
    std::array<std::size_t, 4> four{first, lo, hi, end - 1};
    std::sort(four.begin(), four.end());
    for (const std::size_t i : four)
      if (keep.empty() || keep.back() != i) keep.push_back(i);
  }
  return keep;
}

}  // namespace syntune
