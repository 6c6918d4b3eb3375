#include "engine/map/rng.hpp"

#include <cmath>

namespace pitwall::engine {

std::size_t FitRng::below(std::size_t n) {
  const std::uint64_t range = static_cast<std::uint64_t>(n);
  // Largest multiple of `range` that fits: words at or above it are rejected.
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;
  std::uint64_t word = gen_();
  while (word >= limit) word = gen_();
  return static_cast<std::size_t>(word % range);
}

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::vector<std::size_t> permutation(std::size_t n, std::uint64_t seed) {
  std::vector<std::size_t> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = i;
  FitRng rng(seed);
  for (std::size_t i = n; i > 1; --i) {
    const std::size_t j = rng.below(i);
    std::swap(p[i - 1], p[j]);
  }
  return p;
}

std::vector<bool> validation_split(std::size_t n, double validation_fraction, std::uint64_t seed) {
  std::vector<bool> is_validation(n, false);
  const auto count =
      static_cast<std::size_t>(std::llround(validation_fraction * static_cast<double>(n)));
  const std::vector<std::size_t> p = permutation(n, seed);
  for (std::size_t k = 0; k < count && k < n; ++k) is_validation[p[k]] = true;
  return is_validation;
}

}  // namespace pitwall::engine
