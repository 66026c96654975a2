#include "vio/initializer/gyro_rotation_factor.h"

#include "vio/core/so3.h"

namespace vio {
namespace {

// Columns of the left-multiplication matrix of q (x, y, z, w storage) that act on the vector part.
Eigen::Matrix<double, 4, 3> LeftVectorColumns(const Eigen::Quaterniond& q) {
  Eigen::Matrix<double, 4, 3> m;
  m.topRows<3>() = q.w() * Eigen::Matrix3d::Identity() + Hat(q.vec());
  m.bottomRows<1>() = -q.vec().transpose();
  return m;
}

}  // namespace

GyroRotationMeasurement GyroRotationMeasurement::FromPreintegration(const ImuPreintegration& pim,
                                                                    const Eigen::Quaterniond& q_ci_cj,
                                                                    const Eigen::Vector3d& omega_ci,
                                                                    const Eigen::Vector3d& omega_cj) {
  GyroRotationMeasurement m;
  m.delta_q = pim.delta_q();
  m.dR_dbg = pim.dR_dbg();
  m.bg_lin = pim.linearization_bg();
  m.q_ci_cj = q_ci_cj;
  m.omega_ci = omega_ci;
  m.omega_cj = omega_cj;
  return m;
}

Eigen::Vector3d EvaluateGyroRotationResidual(const GyroRotationMeasurement& m, const Eigen::Quaterniond& q_b_c,
                                             double dtd, const Eigen::Vector3d& bg, GyroRotationJacobians* jacobians) {
  // Notation of the header: A = dR(bg)^T, X = R_b_c, M = Exp(w_i dtd) R_ci_cj Exp(-w_j dtd), E = A X M X^T.
  const Eigen::Vector3d u = -m.dR_dbg * (bg - m.bg_lin);
  const Eigen::Matrix3d exp_u = so3::Exp(u);
  const Eigen::Matrix3d A = exp_u * m.delta_q.toRotationMatrix().transpose();
  const Eigen::Matrix3d X = q_b_c.toRotationMatrix();
  const Eigen::Matrix3d N = m.q_ci_cj.toRotationMatrix() * so3::Exp(-m.omega_cj * dtd);
  const Eigen::Matrix3d M = so3::Exp(m.omega_ci * dtd) * N;
  const Eigen::Matrix3d E = A * X * M * X.transpose();
  Eigen::Vector3d r = so3::Log(E);
  if (jacobians != nullptr) {
    const Eigen::Matrix3d jr_inv = so3::RightJacobianInverse(r);
    // R_b_c Exp(phi):  E' = E Exp(X (M^T - I) phi).
    jacobians->d_rotation = jr_inv * X * (M.transpose() - Eigen::Matrix3d::Identity());
    // dtd + e:  M' = M Exp((N^T w_i - w_j) e),  E' = E Exp(X (N^T w_i - w_j) e).
    jacobians->d_td = jr_inv * X * (N.transpose() * m.omega_ci - m.omega_cj);
    // bg + e:  A' = Exp(u - J_bg e) dR_bar^T = Exp(-Jl(u) J_bg e) A,  E' = E Exp(-E^T Jl(u) J_bg e).
    jacobians->d_bg = -jr_inv * E.transpose() * so3::LeftJacobian(u) * m.dR_dbg;
    // R_ci_cj Exp(psi):  M' = M Exp(Q^T psi) with Q = Exp(-w_j dtd),  E' = E Exp(X Q^T psi).
    jacobians->d_camera = jr_inv * X * so3::Exp(m.omega_cj * dtd);
  }
  return r;
}

bool RightQuaternionManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  const Eigen::Map<const Eigen::Vector3d> phi(delta);
  Eigen::Map<Eigen::Quaterniond> out(x_plus_delta);
  out = (q * so3::ExpQuaternion(phi)).normalized();
  return true;
}

bool RightQuaternionManifold::PlusJacobian(const double* x, double* jacobian) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  Eigen::Map<Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> J(jacobian);
  J = 0.5 * LeftVectorColumns(q);
  return true;
}

bool RightQuaternionManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Map<const Eigen::Quaterniond> qy(y);
  const Eigen::Map<const Eigen::Quaterniond> qx(x);
  Eigen::Map<Eigen::Vector3d> out(y_minus_x);
  out = so3::Log(qx.conjugate() * qy);
  return true;
}

bool RightQuaternionManifold::MinusJacobian(const double* x, double* jacobian) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> J(jacobian);
  J = RightQuaternionPlusJacobianPseudoInverse(q);
  return true;
}

Eigen::Matrix<double, 3, 4> RightQuaternionPlusJacobianPseudoInverse(const Eigen::Quaterniond& q) {
  // The columns of the left-multiplication matrix are orthonormal for a unit quaternion.
  return 2.0 * LeftVectorColumns(q.normalized()).transpose();
}

bool GyroRotationFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Map<const Eigen::Quaterniond> q_b_c(parameters[0]);
  const double dtd = parameters[1][0];
  const Eigen::Map<const Eigen::Vector3d> bg(parameters[2]);
  GyroRotationJacobians J;
  const bool want_jacobians = jacobians != nullptr;
  const Eigen::Vector3d r =
      EvaluateGyroRotationResidual(measurement_, q_b_c.normalized(), dtd, bg, want_jacobians ? &J : nullptr);
  Eigen::Map<Eigen::Vector3d> residual(residuals);
  residual = sqrt_information_ * r;
  if (!want_jacobians) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> j(jacobians[0]);
    j = sqrt_information_ * J.d_rotation * RightQuaternionPlusJacobianPseudoInverse(q_b_c.normalized());
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<Eigen::Vector3d> j(jacobians[1]);
    j = sqrt_information_ * J.d_td;
  }
  if (jacobians[2] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j(jacobians[2]);
    j = sqrt_information_ * J.d_bg;
  }
  return true;
}

bool VisualGyroRotationFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Quaterniond q_ci_c0 = Eigen::Map<const Eigen::Quaterniond>(parameters[0]).normalized();
  const Eigen::Quaterniond q_cj_c0 = Eigen::Map<const Eigen::Quaterniond>(parameters[1]).normalized();
  const Eigen::Quaterniond q_b_c = Eigen::Map<const Eigen::Quaterniond>(parameters[2]).normalized();
  const double dtd = parameters[3][0];
  const Eigen::Map<const Eigen::Vector3d> bg(parameters[4]);
  GyroRotationMeasurement m = measurement_;
  m.q_ci_cj = q_ci_c0 * q_cj_c0.conjugate();
  GyroRotationJacobians J;
  const bool want_jacobians = jacobians != nullptr;
  const Eigen::Vector3d r = EvaluateGyroRotationResidual(m, q_b_c, dtd, bg, want_jacobians ? &J : nullptr);
  Eigen::Map<Eigen::Vector3d> residual(residuals);
  residual = sqrt_information_ * r;
  if (!want_jacobians) return true;
  // R_ci_c0 Exp(phi_i) R_cj_c0^T = R_ci_cj Exp(R_cj_c0 phi_i); R_ci_c0 (R_cj_c0 Exp(phi_j))^T = R_ci_cj Exp(-R_cj_c0
  // phi_j).
  const Eigen::Matrix3d d_phi_i = sqrt_information_ * J.d_camera * q_cj_c0.toRotationMatrix();
  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> j(jacobians[0]);
    j = d_phi_i * RightQuaternionPlusJacobianPseudoInverse(q_ci_c0);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> j(jacobians[1]);
    j = -d_phi_i * RightQuaternionPlusJacobianPseudoInverse(q_cj_c0);
  }
  if (jacobians[2] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> j(jacobians[2]);
    j = sqrt_information_ * J.d_rotation * RightQuaternionPlusJacobianPseudoInverse(q_b_c);
  }
  if (jacobians[3] != nullptr) {
    Eigen::Map<Eigen::Vector3d> j(jacobians[3]);
    j = sqrt_information_ * J.d_td;
  }
  if (jacobians[4] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j(jacobians[4]);
    j = sqrt_information_ * J.d_bg;
  }
  return true;
}

}  // namespace vio
