#pragma once
// SO(3) x R3 interpolation of two clone poses (Eckenhoff et al. eq. 20-22) and its Jacobians
// (eq. 28), in the perturbation convention of vio/msckf/state.h:
//   R_k = R_1 Exp(lambda Log(R_1^T R_2)),  p_k = (1 - lambda) p_1 + lambda p_2.

#include <Eigen/Core>

#include "vio/core/se3.h"

namespace vio::msckf {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Jacobians of the interpolated pose's perturbation [dtheta_k, dp_k].
struct InterpolationJacobians {
  Matrix6d d_k_d_1;  ///< w.r.t. [dtheta_1, dp_1]
  Matrix6d d_k_d_2;  ///< w.r.t. [dtheta_2, dp_2]
  Vector6d d_k_d_lambda;
};

/// The pose at fraction `lambda` from T_w_1 to T_w_2 (se3::InterpolateSo3xR3) and, optionally,
/// its Jacobians.
Pose InterpolatePose(const Pose& T_w_1, const Pose& T_w_2, double lambda, InterpolationJacobians* jacobians);

}  // namespace vio::msckf
