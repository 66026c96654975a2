#include "vio/msckf/interpolation.h"

#include "vio/core/so3.h"

namespace vio::msckf {

// With theta = Log(R_1^T R_2) and right perturbations R_1 Exp(d1), R_2 Exp(d2):
//   theta' = theta + Jr^-1(theta) (d2 - Exp(-theta) d1)
//   R_k'   = R_1 Exp(d1) Exp(lambda theta') = R_k Exp(Exp(-lambda theta) d1 + lambda Jr(lambda theta) dtheta),
// hence dk/d1 = Exp(-lambda theta) - lambda Jr(lambda theta) Jr^-1(theta) Exp(-theta), and
// dk/d2 = lambda Jr(lambda theta) Jr^-1(theta) (the paper's eq. 28 for R_w_b); theta is an
// eigenvector of Jr(lambda theta), so dk/dlambda = theta. The position is linear in both ends.
Pose InterpolatePose(const Pose& T_w_1, const Pose& T_w_2, double lambda, InterpolationJacobians* jacobians) {
  Pose T_w_k = se3::InterpolateSo3xR3(T_w_1, T_w_2, lambda);
  if (jacobians == nullptr) return T_w_k;
  const Eigen::Vector3d theta = so3::Log(T_w_1.q().conjugate() * T_w_2.q());
  const Eigen::Matrix3d a = lambda * so3::RightJacobian(lambda * theta) * so3::RightJacobianInverse(theta);
  jacobians->d_k_d_1.setZero();
  jacobians->d_k_d_2.setZero();
  jacobians->d_k_d_1.topLeftCorner<3, 3>() = so3::Exp(-lambda * theta) - a * so3::Exp(-theta);
  jacobians->d_k_d_2.topLeftCorner<3, 3>() = a;
  jacobians->d_k_d_1.bottomRightCorner<3, 3>() = (1.0 - lambda) * Eigen::Matrix3d::Identity();
  jacobians->d_k_d_2.bottomRightCorner<3, 3>() = lambda * Eigen::Matrix3d::Identity();
  jacobians->d_k_d_lambda << theta, T_w_2.p() - T_w_1.p();
  return T_w_k;
}

}  // namespace vio::msckf
