#pragma once
/// A seeded random generator passed explicitly (there is no global RNG in gesture2path).
///
/// xoshiro256** seeded through splitmix64, with its own uniform and normal transforms so that the
/// same seed gives the same numbers with every compiler and standard library.

#include <cstdint>
#include <string_view>

namespace g2p {

class Rng {
 public:
  explicit Rng(uint64_t seed);

  /// A generator for a named, numbered sub-stream: the same (seed, name, index) always gives the
  /// same stream, independent of how many numbers the parent has drawn. Use it to give each
  /// episode / participant / trial its own reproducible randomness.
  static Rng Stream(uint64_t seed, std::string_view name, uint64_t index = 0);

  uint64_t NextU64();
  /// Uniform in [0, 1).
  double Uniform01();
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  /// Uniform integer in [lo, hi] (inclusive).
  int64_t UniformInt(int64_t lo, int64_t hi);
  /// Normal(mean, stddev) by the Box-Muller transform.
  double Normal(double mean = 0.0, double stddev = 1.0);
  bool Bernoulli(double p) { return Uniform01() < p; }

  // UniformRandomBitGenerator, so std::shuffle works (its results are libstdc++-specific; use
  // Shuffle below for portable results).
  using result_type = uint64_t;
  static constexpr uint64_t min() { return 0; }
  static constexpr uint64_t max() { return ~uint64_t{0}; }
  uint64_t operator()() { return NextU64(); }

  /// Fisher-Yates shuffle with this generator.
  template <class It>
  void Shuffle(It first, It last) {
    const auto n = last - first;
    for (auto i = n - 1; i > 0; --i) {
      const auto j = UniformInt(0, i);
      std::swap(first[i], first[j]);
    }
  }

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace g2p
