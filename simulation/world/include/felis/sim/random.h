// Deterministic random numbers for the simulation: the same seed gives the same numbers on every
// platform and standard library (std::*_distribution are implementation-defined, so none is used).
//
//   Rng rng(derive_seed(scenario_seed, kStreamTof, frame, sensor));
//   double n = rng.normal();     // N(0, 1), ziggurat
//   double u = rng.uniform();    // [0, 1)
//
// Streams are derived from a root seed and stream identifiers (derive_seed), so a component can
// draw its numbers independently of how many others draw theirs, in any order or thread.
// C++17-clean: included by the Simbody plant (C++17).
#pragma once

#include <array>
#include <cstdint>

namespace felis::sim {

namespace internal {
// Ziggurat tables for Rng::normal (random.cpp): layer bounds k (2^31 scale), widths w, densities f.
extern const std::uint32_t kZigguratK[128];
extern const double kZigguratW[128];
extern const double kZigguratF[128];
}  // namespace internal

// SplitMix64 finaliser: a bijective 64-bit mix (Steele, Lea, Flood 2014).
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A seed for the stream (a, b, c) of a root seed.
constexpr std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0,
                                    std::uint64_t c = 0) {
  return mix64(mix64(mix64(mix64(seed) ^ a) ^ b) ^ c);
}

// xoshiro256++ (Blackman, Vigna 2019), seeded through SplitMix64. Copyable: a copy continues the
// same sequence, so a state can be saved, logged and replayed.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    for (auto& w : s_) {
      seed += 0x9e3779b97f4a7c15ull;
      w = mix64(seed - 0x9e3779b97f4a7c15ull);
    }
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1), 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Standard normal N(0, 1): Marsaglia-Tsang ziggurat, 128 layers (exact distribution). The
  // fast path (98.8 % of draws) is inline: one 64-bit draw, one table compare.
  double normal() {
    double unused;
    return normal_and_uniform(unused);
  }
  // A standard normal and, from otherwise unused bits of the same draw, an independent uniform
  // in [0, 1) with 25-bit resolution (sensor models draw both per ray).
  double normal_and_uniform(double& u) {
    const std::uint64_t bits = next();
    u = static_cast<double>((bits >> 7) & 0x1FFFFFFu) * 0x1.0p-25;
    const auto hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits >> 32));
    const unsigned iz = static_cast<unsigned>(bits & 127u);
    const std::uint32_t mag = hz < 0 ? 0u - static_cast<std::uint32_t>(hz) : static_cast<std::uint32_t>(hz);
    if (mag < internal::kZigguratK[iz]) return hz * internal::kZigguratW[iz];
    return normal_slow(hz, iz);
  }

  const std::array<std::uint64_t, 4>& state() const { return s_; }
  bool operator==(const Rng& o) const { return s_ == o.s_; }
  bool operator!=(const Rng& o) const { return s_ != o.s_; }

 private:
  double normal_slow(std::int32_t hz, unsigned iz);
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> s_{};
};

}  // namespace felis::sim
