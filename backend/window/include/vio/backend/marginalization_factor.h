#pragma once
// Cost function of a LinearPrior: r(x) = r0 + J (x [-] x0) (see linear_prior.h).
//
// Parameter blocks: the prior's blocks in order, with their ambient sizes. The residual is
// differentiated exactly through [-] (for pose blocks d Minus(x, x0) / dx = Jr^-1 on the rotation,
// see PoseManifold::MinusJacobianAt) while J itself stays frozen at x0.

#include <memory>

#include <ceres/cost_function.h>

#include "vio/backend/linear_prior.h"

namespace vio {

class MarginalizationFactor final : public ceres::CostFunction {
 public:
  explicit MarginalizationFactor(std::shared_ptr<const LinearPrior> prior);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  const LinearPrior& prior() const { return *prior_; }
  /// The prior's parameter blocks, in the order AddResidualBlock expects them.
  std::vector<double*> ParameterBlocks() const;

 private:
  std::shared_ptr<const LinearPrior> prior_;
};

}  // namespace vio
