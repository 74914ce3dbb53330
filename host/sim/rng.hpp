// Deterministic pseudo-random numbers for the simulator.
//
// Why our own generator: a run must reproduce bit for bit from its seed on any standard library,
// and std::normal_distribution & co. are implementation-defined. xoshiro256** (Blackman & Vigna)
// seeded through splitmix64; uniform doubles from the top 53 bits; normals by Box-Muller.
// Each subsystem (sonar, navigation drift, ...) draws from its own stream so that changing how
// often one of them draws does not shift the others.
// Thread-safety: an Rng object is not shared between threads.
#pragma once

#include <cmath>
#include <cstdint>

namespace uvp::sim {

class Rng {
 public:
  // stream: a small id per subsystem; (seed, stream) pairs give independent sequences.
  explicit Rng(std::uint64_t seed = 1, std::uint64_t stream = 0) { reseed(seed, stream); }

  void reseed(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t x = seed ^ (0x9E3779B97F4A7C15ull * (stream + 1));
    for (auto& w : s_) w = splitmix(x);
    has_spare_ = false;
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // True with probability p.
  bool bernoulli(double p) { return uniform() < p; }
  // Standard normal (Box-Muller, the second value is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Stream ids, one per subsystem.
enum RngStream : std::uint64_t { kStreamSonar = 1, kStreamDrift = 2, kStreamAutonomy = 3 };

}  // namespace uvp::sim
