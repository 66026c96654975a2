#pragma once
// Stage-1 residual: rotation difference between preintegrated gyro and interpolated camera rotations
// (Huang, Liu & Wan eq. 24, written in this project's conventions).
//
// For consecutive keyframes i, j with camera stamps t_i, t_j the IMU is preintegrated over
// [t_i + td0, t_j + td0] (td0: the compensation already applied). The remaining time-offset
// increment dtd = td - td0 shifts the camera to stamps t - dtd, interpolated with the camera's
// angular rate w (in c, rad/s): R_c0_c(t - dtd) ~= R_c0_c(t) Exp(-w dtd). Then
//   R_bi_bj = R_b_c Exp(w_i dtd) R_ci_cj Exp(-w_j dtd) R_b_c^T,
//   r       = Log( dR(bg)^T R_bi_bj ),    dR(bg) = dR_bar Exp(J_bg (bg - bg_lin)).
// Huang's t_d equals -td (vio/core/time.h).
//
// Parameter blocks and residual order:
//   q_b_c   [4]  Eigen storage x, y, z, w, on RightQuaternionManifold (R Exp(phi)).
//   dtd     [1]  seconds.
//   bg      [3]  rad/s.
//   residual [3] whitened rotation error (sqrt_information * r).

#include <ceres/manifold.h>
#include <ceres/sized_cost_function.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/preintegration.h"

namespace vio {

/// Tangent-space Jacobians of the unwhitened residual r.
struct GyroRotationJacobians {
  Eigen::Matrix3d d_rotation;  ///< w.r.t. phi in R_b_c Exp(phi).
  Eigen::Vector3d d_td;        ///< w.r.t. dtd.
  Eigen::Matrix3d d_bg;        ///< w.r.t. bg.
  /// w.r.t. psi in R_ci_cj Exp(psi): the camera rotation as a variable (VisualGyroRotationFactor).
  Eigen::Matrix3d d_camera;
};

/// What one keyframe pair contributes; the angular rates come from the SfM rotations.
struct GyroRotationMeasurement {
  Eigen::Quaterniond delta_q = Eigen::Quaterniond::Identity();  ///< dR_bar at bg_lin.
  Eigen::Matrix3d dR_dbg = Eigen::Matrix3d::Zero();
  Eigen::Vector3d bg_lin = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ci_cj = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_ci = Eigen::Vector3d::Zero();  ///< Camera angular rate at t_i, in c_i (rad/s).
  Eigen::Vector3d omega_cj = Eigen::Vector3d::Zero();  ///< ... at t_j, in c_j.

  static GyroRotationMeasurement FromPreintegration(const ImuPreintegration& pim, const Eigen::Quaterniond& q_ci_cj,
                                                    const Eigen::Vector3d& omega_ci, const Eigen::Vector3d& omega_cj);
};

/// Unwhitened residual r (radians) and, when `jacobians` is given, its tangent Jacobians.
Eigen::Vector3d EvaluateGyroRotationResidual(const GyroRotationMeasurement& m, const Eigen::Quaterniond& q_b_c,
                                             double dtd, const Eigen::Vector3d& bg,
                                             GyroRotationJacobians* jacobians = nullptr);

/// Quaternion manifold with the right perturbation q (+) phi = q * Exp(phi) and its exact
/// Plus/Minus Jacobians; Eigen storage x, y, z, w.
class RightQuaternionManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// d(quaternion)/d(phi) pseudo-inverse: maps a tangent Jacobian J (rows x 3) to the ambient Jacobian
/// J * PlusJacobianPseudoInverse (rows x 4) that Ceres expects with RightQuaternionManifold.
Eigen::Matrix<double, 3, 4> RightQuaternionPlusJacobianPseudoInverse(const Eigen::Quaterniond& q);

/// Ceres cost of one keyframe pair, analytic Jacobians.
class GyroRotationFactor final : public ceres::SizedCostFunction<3, 4, 1, 3> {
 public:
  GyroRotationFactor(const GyroRotationMeasurement& measurement, const Eigen::Matrix3d& sqrt_information)
      : measurement_(measurement), sqrt_information_(sqrt_information) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  GyroRotationMeasurement measurement_;
  Eigen::Matrix3d sqrt_information_;
};

/// The same residual with the camera rotations as variables, for the joint visual-gyroscope bundle
/// adjustment; `measurement.q_ci_cj` is ignored. Parameter blocks and residual order:
///   q_ci_c0 [4]  rotation of c0 into keyframe i's camera (Eigen x, y, z, w), RightQuaternionManifold.
///   q_cj_c0 [4]  ... keyframe j's.
///   q_b_c [4], dtd [1], bg [3] as in GyroRotationFactor.
class VisualGyroRotationFactor final : public ceres::SizedCostFunction<3, 4, 4, 4, 1, 3> {
 public:
  VisualGyroRotationFactor(const GyroRotationMeasurement& measurement, const Eigen::Matrix3d& sqrt_information)
      : measurement_(measurement), sqrt_information_(sqrt_information) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  GyroRotationMeasurement measurement_;
  Eigen::Matrix3d sqrt_information_;
};

}  // namespace vio
