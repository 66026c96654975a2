#include "vio/core/se3.h"

#include "lie_coefficients.h"
#include "vio/core/so3.h"

namespace vio {

Pose Pose::FromMatrix(const Eigen::Matrix4d& T) {
  return Pose(Eigen::Matrix3d(T.topLeftCorner<3, 3>()), Eigen::Vector3d(T.topRightCorner<3, 1>()));
}

Eigen::Matrix4d Pose::Matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R();
  T.topRightCorner<3, 1>() = p_;
  return T;
}

Matrix6d Pose::Adjoint() const {
  const Eigen::Matrix3d R_ab = R();
  Matrix6d ad = Matrix6d::Zero();
  ad.topLeftCorner<3, 3>() = R_ab;
  ad.topRightCorner<3, 3>() = vio::Hat(p_) * R_ab;
  ad.bottomRightCorner<3, 3>() = R_ab;
  return ad;
}

namespace se3 {
namespace {

Eigen::Vector3d Rho(const Vector6d& xi) { return xi.head<3>(); }
Eigen::Vector3d Phi(const Vector6d& xi) { return xi.tail<3>(); }

// Barfoot's Q(rho, phi): the top-right block of the SE(3) left Jacobian.
Eigen::Matrix3d BarfootQ(const Vector6d& xi) {
  const Eigen::Matrix3d rho_hat = vio::Hat(Rho(xi));
  const Eigen::Matrix3d phi_hat = vio::Hat(Phi(xi));
  const double theta = Phi(xi).norm();
  const Eigen::Matrix3d phi_rho = phi_hat * rho_hat;
  const Eigen::Matrix3d rho_phi = rho_hat * phi_hat;
  const Eigen::Matrix3d phi_rho_phi = phi_rho * phi_hat;
  return 0.5 * rho_hat + lie_internal::ThetaMinusSinOverTheta3(theta) * (phi_rho + rho_phi + phi_rho_phi) +
         lie_internal::QCoefficient2(theta) * (phi_hat * phi_rho + rho_phi * phi_hat - 3.0 * phi_rho_phi) +
         lie_internal::QCoefficient3(theta) * (phi_rho_phi * phi_hat + phi_hat * phi_rho_phi);
}

}  // namespace

Pose Exp(const Vector6d& xi) {
  return Pose(so3::ExpQuaternion(Phi(xi)), Eigen::Vector3d(so3::LeftJacobian(Phi(xi)) * Rho(xi)));
}

Vector6d Log(const Pose& T) {
  const Eigen::Vector3d phi = so3::Log(T.q());
  Vector6d xi;
  xi << so3::LeftJacobianInverse(phi) * T.p(), phi;
  return xi;
}

Eigen::Matrix4d Hat(const Vector6d& xi) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = vio::Hat(Phi(xi));
  m.topRightCorner<3, 1>() = Rho(xi);
  return m;
}

Vector6d Vee(const Eigen::Matrix4d& m) {
  Vector6d xi;
  xi << m.topRightCorner<3, 1>(), vio::Vee(m.topLeftCorner<3, 3>());
  return xi;
}

Matrix6d LeftJacobian(const Vector6d& xi) {
  const Eigen::Matrix3d J = so3::LeftJacobian(Phi(xi));
  Matrix6d jac = Matrix6d::Zero();
  jac.topLeftCorner<3, 3>() = J;
  jac.topRightCorner<3, 3>() = BarfootQ(xi);
  jac.bottomRightCorner<3, 3>() = J;
  return jac;
}

Matrix6d LeftJacobianInverse(const Vector6d& xi) {
  const Eigen::Matrix3d J_inv = so3::LeftJacobianInverse(Phi(xi));
  Matrix6d jac = Matrix6d::Zero();
  jac.topLeftCorner<3, 3>() = J_inv;
  jac.topRightCorner<3, 3>() = -J_inv * BarfootQ(xi) * J_inv;
  jac.bottomRightCorner<3, 3>() = J_inv;
  return jac;
}

// Jr(xi) = Jl(-xi) holds for SE(3) as for SO(3).
Matrix6d RightJacobian(const Vector6d& xi) { return LeftJacobian(-xi); }

Matrix6d RightJacobianInverse(const Vector6d& xi) { return LeftJacobianInverse(-xi); }

Pose InterpolateSo3xR3(const Pose& a, const Pose& b, double alpha) {
  // mc-VINS eq. 20 written for R_w_b instead of JPL's R_b_w: R = R_a Exp(alpha Log(R_a^T R_b)).
  const Eigen::Vector3d delta = so3::Log(a.q().conjugate() * b.q());
  return Pose(a.q() * so3::ExpQuaternion(alpha * delta), (1.0 - alpha) * a.p() + alpha * b.p());
}

}  // namespace se3
}  // namespace vio
