#pragma once
// Small, portable random numbers: the same seed gives the same stream on every platform and
// standard library (std::*_distribution does not promise that), which seeded runs rely on.

#include <cmath>
#include <cstdint>

namespace biotrack {

/// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit generator with good statistical quality.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  /// Standard normal by Box-Muller (both variates are used).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * 3.14159265358979323846 * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * 3.14159265358979323846 * u2);
  }

 private:
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// A seed for stream k derived from a base seed, independent of how streams are scheduled.
inline std::uint64_t DeriveSeed(std::uint64_t base, std::uint64_t k) {
  SplitMix64 g(base * 0x9e3779b97f4a7c15ULL + k + 1);
  g.Next();
  return g.Next();
}

}  // namespace biotrack
