#pragma once
// Marginalization by the Schur complement: the parameter blocks to drop and every residual block
// that touches them become one LinearPrior on the other blocks those residuals touch.
//
// The residual blocks are linearized at the problem's current values (loss functions applied as
// Ceres applies them), stacked into H = sum J^T J and g = sum J^T r over the blocks' tangent
// spaces, and the dropped coordinates m are eliminated:
//   H* = H_kk - H_km H_mm^+ H_mk,    g* = g_k - H_km H_mm^+ g_m.
// H* = J^T J and g* = J^T r0 are factored by an eigen-decomposition, so that the prior
// r = r0 + J (x [-] x0) reproduces the quadratic model 0.5 dx^T H* dx + g*^T dx.
// Both pseudo-inverses act on the Jacobi-scaled matrices (unit diagonal), which makes the
// eigenvalue threshold independent of the physical units of the blocks.

#include <vector>

#include <ceres/problem.h>

#include "vio/backend/linear_prior.h"
#include "vio/backend/options.h"
#include "vio/core/status.h"

namespace vio {

/// Builds the prior left by dropping `dropped` from `problem` (which is not modified). Kept blocks
/// that are constant in the problem contribute nothing and are not part of the prior; kept blocks
/// must be Euclidean or use PoseManifold. The caller then removes the dropped blocks (Ceres also
/// removes the residual blocks that were marginalized) and adds a MarginalizationFactor unless the
/// prior is empty. The prior's linearization point is the kept blocks' current values.
StatusOr<LinearPrior> Marginalize(const ceres::Problem& problem, const std::vector<double*>& dropped,
                                  const MarginalizationOptions& options = {});

}  // namespace vio
