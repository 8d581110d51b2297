#pragma once
// SplitMix64 (Steele, Lea, Flood 2014), the optimisers' one mixing function: the search seeds
// (search_seed), Nelder–Mead's step jitter, NSGA-II's and CMA-ES's seeds and CMA-ES's first
// population. The k-th number of the stream that starts at s is splitmix64(s + k · increment).
#include <cstdint>

namespace syntune::optimisers {

inline constexpr std::uint64_t kSplitMix64Increment = 0x9E3779B97F4A7C15ULL;

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += kSplitMix64Increment;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace syntune::optimisers
