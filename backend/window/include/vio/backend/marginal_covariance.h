#pragma once
// The covariance of one parameter block of a Ceres problem, with one-dimensional blocks (the
// landmarks' inverse depths) eliminated by their Schur complement first: what ceres::Covariance
// gives for the window's newest pose, at a fraction of the cost of its sparse QR of the whole
// Jacobian (the reduced system is the states' only, about 170 coordinates).

#include <optional>
#include <vector>

#include <ceres/problem.h>
#include <Eigen/Core>

namespace vio {

/// Covariance of `block` in its tangent space: the inverse of the Gauss-Newton information
/// sum J^T J of every residual block at the problem's current values, loss functions applied (as
/// ceres::Covariance does by default), over every parameter block that is not constant, after the
/// blocks of `eliminated` (tangent size 1, no residual block touching two of them) are eliminated.
/// Nothing when `block` is constant or not in the problem, when `eliminated` breaks those
/// conditions or a block of it carries no information, when a residual block does not evaluate, or
/// when the reduced information is not positive definite with a reciprocal condition number of at
/// least `min_reciprocal_condition_number` (ceres::Covariance's default): a problem with a gauge
/// freedom, for instance, gets nothing rather than a pseudo-inverse.
std::optional<Eigen::MatrixXd> MarginalCovariance(const ceres::Problem& problem, const double* block,
                                                  const std::vector<double*>& eliminated,
                                                  double min_reciprocal_condition_number = 1e-14);

}  // namespace vio
