#pragma once
// Internal: moves a point from its host camera into a target camera through the body poses at
// the two capture instants, with the Jacobians shared by both reprojection factors.

#include <Eigen/Core>

#include "vio/backend/parameter_blocks.h"
#include "vio/backend/reprojection_factor_imu_interp.h"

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

/// The motion of `obs`'s state over shift = td - obs.td_ref.
BodyMotion MotionOf(const InterpolatedObservation& obs, double td);

/// One pose at its capture instant: R' = R E, p' = p + R v_shift.
struct CapturePose {
  Eigen::Matrix3d R_state;  ///< R of the keyframe state (w from b)
  Eigen::Vector3d p;        ///< p' (m, in w)
  Eigen::Matrix3d E;        ///< Exp(angular_rate_b shift)
  Eigen::Vector3d v_shift;  ///< velocity_b shift (m, in b)
};

/// Pose block in the layout of parameter_blocks.h (T_w_b).
CapturePose MoveToCapture(const double* pose, const BodyMotion& motion);

/// The capture pose of one keyframe at the current evaluation point, computed once for all the
/// factors that see the keyframe (an Exp and a rotation matrix per factor otherwise dominate
/// their cost). Keyed by value: Find answers only for exactly the inputs of the last Update, so
/// a stale cache costs a recomputation, never a wrong result.
class CapturePoseCache {
 public:
  void Update(const double* pose, const BodyMotion& motion);
  /// The pose MoveToCapture(pose, motion) would return, or nullptr when the inputs differ.
  const CapturePose* Find(const double* pose, const BodyMotion& motion) const;

 private:
  bool Matches(const double* pose, const BodyMotion& motion) const;

  bool valid_ = false;
  double pose_[kPoseBlockSize] = {};
  BodyMotion motion_;
  CapturePose capture_;
};

/// p_c_target and what its derivatives need (see TransferJacobians); refers to the two capture
/// poses, which must outlive it.
struct Transfer {
  Eigen::Vector3d p_c_target;
  Eigen::Vector3d p_c_host;
  Eigen::Vector3d p_b_host;    ///< the point in the host body at its capture instant
  Eigen::Vector3d p_b_target;  ///< ... and in the target body
  Eigen::Matrix3d R_b_c;
  const CapturePose* host = nullptr;
  const CapturePose* target = nullptr;
};

/// `extrinsic` in the pose-block layout (T_b_c).
Transfer TransferPoint(const CapturePose& host, const CapturePose& target, const double* extrinsic,
                       const Eigen::Vector3d& p_c_host);

/// Normalized-plane projection [x / z, y / z] and its 2x3 derivative.
struct Projection {
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> d_point;
};
Projection Project(const Eigen::Vector3d& p_c);

/// Derivatives of a 2-vector residual r(p_c_target), contracted with d r / d p_c_target first so
/// that every product is 2x3 (the residual rows are what Ceres needs, never the 3x3 blocks).
/// Pose columns in the PoseManifold tangent [dp, dtheta].
struct TransferJacobians {
  Eigen::Matrix<double, 2, 6> host_pose;
  Eigen::Matrix<double, 2, 6> target_pose;
  Eigen::Matrix<double, 2, 6> extrinsic;
  Eigen::Matrix<double, 2, 3> point_host;  ///< d r / d p_c_host
  Eigen::Vector2d shift;                   ///< d r / d(common change of both shifts)
};
TransferJacobians DifferentiateTransfer(const Eigen::Matrix<double, 2, 3>& d_residual_d_point, const Transfer& transfer,
                                        const BodyMotion& host_motion, const BodyMotion& target_motion);

/// Ambient Jacobians of the blocks both reprojection factors share, [host pose, target pose,
/// extrinsic, inverse depth] (parameter blocks 0-3); `bearing_host` / rho = p_c_host. Null entries
/// of `jacobians` are skipped.
void WriteGeometryJacobians(const TransferJacobians& d, double const* const* parameters,
                            const Eigen::Vector3d& bearing_host, double rho, double** jacobians);

}  // namespace vio::backend_internal
