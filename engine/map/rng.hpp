#pragma once
// Deterministic random numbers for fitting. std::mt19937_64's output sequence is fixed by the
// standard, but std::shuffle and the std::*_distribution classes are implementation-defined, so
// a fit that used them could differ between standard libraries. Everything here is built on the
// raw 64-bit words only.
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace pitwall::engine {

class FitRng {
 public:
  explicit FitRng(std::uint64_t seed) : gen_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // Uniform integer in [0, n), n > 0, by rejection (no modulo bias).
  std::size_t below(std::size_t n);

 private:
  std::mt19937_64 gen_;
};

// A seed derived from (seed, stream) by SplitMix64, so that restarts and sub-fits get
// independent, reproducible streams.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

// Fisher-Yates permutation of 0..n-1.
std::vector<std::size_t> permutation(std::size_t n, std::uint64_t seed);

// A random split of 0..n-1: `is_validation[i]` for round(validation_fraction * n) indices.
std::vector<bool> validation_split(std::size_t n, double validation_fraction, std::uint64_t seed);

}  // namespace pitwall::engine
