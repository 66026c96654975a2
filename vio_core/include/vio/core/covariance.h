#pragma once
// Summaries of covariance blocks (the initializer's gates, benchmarks, tests).

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace vio {

/// The largest standard deviation of an N x N covariance: the square root of its largest
/// eigenvalue (0 when rounding leaves that negative).
template <int N>
double LargestSigma(const Eigen::Matrix<double, N, N>& covariance) {
  return std::sqrt(
      std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>>(covariance).eigenvalues().maxCoeff()));
}

}  // namespace vio
