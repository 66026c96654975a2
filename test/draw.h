#pragma once
// Random vectors for the tests that reproduce on every compiler and platform.

#include <Eigen/Core>

namespace vio::test {

/// N draws of `dist` as a vector, the last component drawn first, each draw its own statement.
/// C++ leaves the order of function arguments unspecified (GCC evaluates them right to left on
/// x86-64, left to right on aarch64, and clang left to right), so Vector3d(d(rng), d(rng), d(rng))
/// gave each compiler and platform other values for one seed; this keeps x86-64 GCC's order, with
/// which the tests' figures were measured.
template <int N, typename Distribution, typename Rng>
Eigen::Matrix<double, N, 1> DrawVector(Distribution& dist, Rng& rng) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = N - 1; i >= 0; --i) v[i] = dist(rng);
  return v;
}

}  // namespace vio::test
