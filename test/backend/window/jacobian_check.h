#pragma once
// Tangent-space check of a ceres::CostFunction's analytic Jacobians against central differences.

#include <algorithm>
#include <sstream>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>
#include <Eigen/Core>

namespace vio::test {

using DynamicMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct JacobianCheckOptions {
  double step = 1e-6;                ///< Tangent step of the central differences.
  double relative_tolerance = 1e-6;  ///< On |J_analytic - J_numeric| / max(|J_numeric|, 1) per block.
};

/// Analytic tangent Jacobian of block `b` (ambient Jacobian times PlusJacobian) and central
/// differences of the residual along Plus(x_b, +-step e_k). `manifolds[b]` == nullptr: Euclidean.
inline testing::AssertionResult JacobiansMatchNumeric(const ceres::CostFunction& cost,
                                                      const std::vector<double*>& parameters,
                                                      const std::vector<const ceres::Manifold*>& manifolds,
                                                      const JacobianCheckOptions& options = {}) {
  const std::vector<int>& sizes = cost.parameter_block_sizes();
  const int num_residuals = cost.num_residuals();
  if (parameters.size() != sizes.size() || manifolds.size() != sizes.size()) {
    return testing::AssertionFailure() << "parameter/manifold count does not match the cost function";
  }
  std::vector<DynamicMatrix> ambient(sizes.size());
  std::vector<double*> jacobian_ptrs(sizes.size());
  for (size_t b = 0; b < sizes.size(); ++b) {
    ambient[b] = DynamicMatrix::Constant(num_residuals, sizes[b], 1e300);  // poison: must be overwritten
    jacobian_ptrs[b] = ambient[b].data();
  }
  Eigen::VectorXd residual(num_residuals);
  if (!cost.Evaluate(parameters.data(), residual.data(), jacobian_ptrs.data())) {
    return testing::AssertionFailure() << "Evaluate with Jacobians failed";
  }

  std::ostringstream report;
  bool ok = true;
  for (size_t b = 0; b < sizes.size(); ++b) {
    const int ambient_size = sizes[b];
    const int tangent_size = manifolds[b] ? manifolds[b]->TangentSize() : ambient_size;
    DynamicMatrix plus_jacobian = DynamicMatrix::Identity(ambient_size, tangent_size);
    if (manifolds[b]) manifolds[b]->PlusJacobian(parameters[b], plus_jacobian.data());
    const DynamicMatrix analytic = ambient[b] * plus_jacobian;

    const Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(parameters[b], ambient_size);
    DynamicMatrix numeric(num_residuals, tangent_size);
    for (int k = 0; k < tangent_size; ++k) {
      Eigen::VectorXd residual_plus(num_residuals), residual_minus(num_residuals);
      for (const double sign : {1.0, -1.0}) {
        Eigen::VectorXd delta = Eigen::VectorXd::Zero(tangent_size);
        delta[k] = sign * options.step;
        Eigen::VectorXd x = x0 + (manifolds[b] ? Eigen::VectorXd::Zero(ambient_size) : delta);
        if (manifolds[b]) manifolds[b]->Plus(x0.data(), delta.data(), x.data());
        Eigen::Map<Eigen::VectorXd>(parameters[b], ambient_size) = x;
        cost.Evaluate(parameters.data(), sign > 0 ? residual_plus.data() : residual_minus.data(), nullptr);
      }
      numeric.col(k) = (residual_plus - residual_minus) / (2.0 * options.step);
    }
    Eigen::Map<Eigen::VectorXd>(parameters[b], ambient_size) = x0;

    const double scale = std::max(numeric.cwiseAbs().maxCoeff(), 1.0);
    const double error = (analytic - numeric).cwiseAbs().maxCoeff() / scale;
    if (!(error <= options.relative_tolerance)) {
      ok = false;
      report << "\nblock " << b << ": relative error " << error << "\nanalytic:\n"
             << analytic << "\nnumeric:\n"
             << numeric << "\n";
    }
  }
  if (!ok) return testing::AssertionFailure() << report.str();
  return testing::AssertionSuccess();
}

}  // namespace vio::test
