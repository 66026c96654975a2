#pragma once
// A small, portable random source: identical sequences for a seed on every platform and standard
// library (std::normal_distribution is not specified bit-exactly across implementations).

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "vio/core/draw_vector.h"

namespace vio::sim::internal {

/// SplitMix64 mixing of one 64-bit value; also used to derive independent seeds.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Seed of an independent stream for (seed, stream, index).
inline uint64_t DeriveSeed(uint64_t seed, uint64_t stream, uint64_t index = 0) {
  return Mix64(Mix64(seed ^ Mix64(stream)) ^ index);
}

class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}

  uint64_t NextU64() {
    state_ += 0x9E3779B97F4A7C15ull;
    uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(NextU64() >> 11) * (1.0 / 9007199254740992.0); }
  /// Standard normal (Box-Muller, both values used).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]: log is finite
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  /// Standard normals as a vector, in vio::DrawVector's portable order.
  Eigen::Vector3d Normal3() {
    return DrawVector<3>([this] { return Normal(); });
  }
  Eigen::Vector2d Normal2() {
    return DrawVector<2>([this] { return Normal(); });
  }

 private:
  uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace vio::sim::internal
