#pragma once
// Internal: moves a point from its host camera into a target camera through the body poses at
// the two capture instants, with the Jacobians shared by both reprojection factors.

#include <Eigen/Core>

namespace vio::backend_internal {

/// Constant-rate motion of the body over `shift` seconds after its keyframe state:
///   R' = R Exp(angular_rate_b shift),  p' = p + R velocity_b shift.
/// Expressed in the body frame so that the factors keep the gauge invariance (yaw and position)
/// of the VIO problem while the rates are held constant.
struct BodyMotion {
  Eigen::Vector3d angular_rate_b = Eigen::Vector3d::Zero();  ///< rad/s, in b
  Eigen::Vector3d velocity_b = Eigen::Vector3d::Zero();      ///< m/s, in b
  double shift = 0.0;                                        ///< s
};

/// p_c_target and its derivatives; pose columns in the PoseManifold tangent [dp, dtheta].
struct Transfer {
  Eigen::Vector3d p_c_target;
  Eigen::Matrix<double, 3, 6> d_host_pose;
  Eigen::Matrix<double, 3, 6> d_target_pose;
  Eigen::Matrix<double, 3, 6> d_extrinsic;
  Eigen::Matrix3d d_point_host;  ///< d p_c_target / d p_c_host
  Eigen::Vector3d d_shift;       ///< d p_c_target / d(common change of both shifts)
};

/// Pose blocks in the layout of parameter_blocks.h (T_w_b of host and target, T_b_c).
/// Without `with_derivatives` only p_c_target is set (the derivative members are left unset).
Transfer TransferPoint(const double* host_pose, const double* target_pose, const double* extrinsic,
                       const Eigen::Vector3d& p_c_host, const BodyMotion& host_motion,
                       const BodyMotion& target_motion, bool with_derivatives);

/// Normalized-plane projection [x / z, y / z] and its 2x3 derivative.
struct Projection {
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> d_point;
};
Projection Project(const Eigen::Vector3d& p_c);

/// Ambient Jacobians of the blocks both reprojection factors share, [host pose, target pose,
/// extrinsic, inverse depth] (parameter blocks 0-3), from the whitened d(residual)/d(p_c_target);
/// `point_host` = bearing_host / rho. Null entries of `jacobians` are skipped.
void WriteGeometryJacobians(const Eigen::Matrix<double, 2, 3>& d_residual_d_point, const Transfer& transfer,
                            double const* const* parameters, const Eigen::Vector3d& bearing_host, double rho,
                            double** jacobians);

}  // namespace vio::backend_internal
