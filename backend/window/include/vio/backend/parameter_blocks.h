#pragma once
// Memory layout of the estimator's parameter blocks: raw double arrays that Ceres optimizes.
//
//   pose        7 doubles  [p_w_b (3, m), q_w_b (4, Eigen order x, y, z, w)]   manifold: PoseManifold
//   speed-bias  9 doubles  [v_w_b (3, m/s), bg (3, rad/s), ba (3, m/s^2)]       Euclidean
//   extrinsic   7 doubles  T_b_c in the pose layout [p_b_c, q_b_c]              manifold: PoseManifold
//   inverse depth 1 double  rho = 1 / z of the landmark in its host camera (1/m)
//   time offset 1 double   td in seconds (vio/core/time.h)
//
// The pose tangent (PoseManifold) is [dp (3), dtheta (3)] with right-multiplicative rotation:
// Plus(x, [dp, dtheta]) = [p + dp, q * Exp(dtheta)]. All factor Jacobians in this module are
// written in that tangent first and mapped to the ambient block with PoseManifold's
// AmbientJacobian (so that ambient * PlusJacobian == tangent exactly).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/se3.h"

namespace vio {

constexpr int kPoseBlockSize = 7;
constexpr int kPoseTangentSize = 6;
constexpr int kSpeedBiasBlockSize = 9;

using PoseBlock = Eigen::Matrix<double, kPoseBlockSize, 1>;
using SpeedBiasBlock = Eigen::Matrix<double, kSpeedBiasBlockSize, 1>;

/// Views of a pose block; `block` must hold kPoseBlockSize doubles.
inline Eigen::Map<const Eigen::Vector3d> PoseBlockPosition(const double* block) {
  return Eigen::Map<const Eigen::Vector3d>(block);
}
inline Eigen::Map<const Eigen::Quaterniond> PoseBlockRotation(const double* block) {
  return Eigen::Map<const Eigen::Quaterniond>(block + 3);
}

/// Packs a pose into the block layout above.
inline PoseBlock ToPoseBlock(const Pose& pose) {
  PoseBlock block;
  block.head<3>() = pose.p();
  block.tail<4>() = pose.q().coeffs();
  return block;
}

/// Reads a pose block (the quaternion is normalized by Pose).
inline Pose FromPoseBlock(const double* block) {
  return Pose(Eigen::Quaterniond(PoseBlockRotation(block)), Eigen::Vector3d(PoseBlockPosition(block)));
}

}  // namespace vio
