#pragma once
// Manifold of a pose block [p (3), q (4, Eigen order x, y, z, w)] (see parameter_blocks.h).
//
//   Plus(x, [dp, dtheta])  = [p + dp, q * Exp(dtheta)]          (rotation perturbed on the right)
//   Minus(y, x)            = [p_y - p_x, Log(q_x^-1 * q_y)]
//
// Minus uses the quaternion logarithm without folding q into the w >= 0 hemisphere (rotation
// angle in [0, 2 pi)), so Plus(x, Minus(y, x)) reproduces y exactly, sign of q included. Both
// Jacobians are exact: PlusJacobian is the derivative of Plus at delta = 0 (not [I; 0]),
// MinusJacobian the derivative of Minus(., x) at y = x.

#include <ceres/manifold.h>
#include <Eigen/Core>

#include "vio/backend/parameter_blocks.h"

namespace vio {

using PoseAmbientJacobian = Eigen::Matrix<double, kPoseTangentSize, kPoseBlockSize, Eigen::RowMajor>;

class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseBlockSize; }
  int TangentSize() const override { return kPoseTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  /// 7x6, row-major.
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  /// 6x7, row-major.
  bool MinusJacobian(const double* x, double* jacobian) const override;

  /// Maps a Jacobian with respect to the tangent at `x` to one with respect to the ambient block:
  /// J_ambient = J_tangent * AmbientJacobian(x), and J_ambient * PlusJacobian(x) == J_tangent.
  /// This is MinusJacobian(x) as a fixed-size matrix.
  static PoseAmbientJacobian AmbientJacobian(const double* x);
  /// The rotation block of AmbientJacobian(x) (3x4, d dtheta / d q in x, y, z, w columns); its other
  /// blocks are [I 0; 0 .], so hot factors apply it block-wise instead of multiplying by zeros.
  static Eigen::Matrix<double, 3, 4> RotationAmbientJacobian(const double* x);

  /// Derivative of Minus(y, x0) with respect to the ambient y at any y (6x7): used by linear priors
  /// whose residual is differentiated away from their linearization point x0.
  static PoseAmbientJacobian MinusJacobianAt(const double* y, const double* x0);
};

}  // namespace vio
