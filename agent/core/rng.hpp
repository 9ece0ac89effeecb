// Deterministic random numbers with a small, serialisable state (xoshiro256** seeded by splitmix64).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace lc::agent {

class Rng {
 public:
  using State = std::array<std::uint64_t, 4>;

  // Seeds the generator; the same seed gives the same sequence on every platform.
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  // Resets the state from a seed (splitmix64 expansion).
  void reseed(std::uint64_t seed) {
    for (auto& word : state_) {
      seed += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      word = z ^ (z >> 31);
    }
  }

  // Next 64 random bits.
  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  // Uniform double in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  // Uniform double in (0, 1], safe for log().
  double uniform01_open_low() { return (static_cast<double>(next_u64() >> 11) + 1.0) * 0x1.0p-53; }

  // Uniform double in [low, high).
  double uniform(double low, double high) { return low + (high - low) * uniform01(); }

  // Uniform integer in [0, n) without modulo bias (n > 0).
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = (~std::uint64_t{0}) - ((~std::uint64_t{0}) % n);
    std::uint64_t x = next_u64();
    while (x >= limit) x = next_u64();
    return x % n;
  }

  // Two independent standard normal draws (Box-Muller).
  std::array<double, 2> normal_pair() {
    const double radius = std::sqrt(-2.0 * std::log(uniform01_open_low()));
    const double angle = 6.283185307179586 * uniform01();
    return {radius * std::cos(angle), radius * std::sin(angle)};
  }

  // Fills n values with standard normal draws (pairs from Box-Muller, no cached value kept).
  template <class Out>
  void fill_normal(Out* out, long n) {
    long i = 0;
    for (; i + 1 < n; i += 2) {
      const auto pair = normal_pair();
      out[i] = static_cast<Out>(pair[0]);
      out[i + 1] = static_cast<Out>(pair[1]);
    }
    if (i < n) out[i] = static_cast<Out>(normal_pair()[0]);
  }

  // The full generator state (for checkpoints).
  const State& state() const { return state_; }
  // Restores a state saved with state().
  void set_state(const State& state) { state_ = state; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  State state_{};  // xoshiro256** state words
};

}  // namespace lc::agent
