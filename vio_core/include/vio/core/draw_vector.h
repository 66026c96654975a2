#pragma once
// Random vectors that reproduce on every compiler and platform, for the simulator, the benchmarks
// and the tests alike.

#include <Eigen/Core>

namespace vio {

/// N values of `draw()` as a vector, the last component drawn first, each draw its own statement.
/// C++ leaves the order of function arguments unspecified (GCC evaluates them right to left on
/// x86-64, left to right on aarch64, and clang left to right), so Vector3d(d(), d(), d()) gave each
/// compiler and platform other values for one seed; this keeps x86-64 GCC's order, with which the
/// figures so far were made.
template <int N, typename Draw>
Eigen::Matrix<double, N, 1> DrawVector(Draw&& draw) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = N - 1; i >= 0; --i) v[i] = draw();
  return v;
}

/// The same, each value a draw of `dist` from `rng`.
template <int N, typename Distribution, typename Rng>
Eigen::Matrix<double, N, 1> DrawVector(Distribution& dist, Rng& rng) {
  return DrawVector<N>([&] { return dist(rng); });
}

}  // namespace vio
