#include "reprojection_transfer.h"

#include <Eigen/Geometry>

#include "vio/backend/parameter_blocks.h"
#include "vio/backend/pose_manifold.h"
#include "vio/core/so3.h"

namespace vio::backend_internal {
namespace {

// Body pose at the capture instant and what its perturbations become there.
struct CapturePose {
  Eigen::Matrix3d R;         ///< R' = R E
  Eigen::Vector3d p;         ///< p' = p + R v shift
  Eigen::Matrix3d E;         ///< Exp(angular_rate shift)
  Eigen::Matrix3d R_state;   ///< R of the keyframe state
  Eigen::Vector3d v_shift;   ///< velocity_b * shift
};

CapturePose MoveToCapture(const double* pose, const BodyMotion& motion) {
  CapturePose c;
  c.R_state = Eigen::Quaterniond(PoseBlockRotation(pose)).toRotationMatrix();
  c.E = so3::Exp(motion.angular_rate_b * motion.shift);
  c.R = c.R_state * c.E;
  c.v_shift = motion.velocity_b * motion.shift;
  c.p = Eigen::Vector3d(PoseBlockPosition(pose)) + c.R_state * c.v_shift;
  return c;
}

}  // namespace

Transfer TransferPoint(const double* host_pose, const double* target_pose, const double* extrinsic,
                       const Eigen::Vector3d& p_c_host, const BodyMotion& host_motion,
                       const BodyMotion& target_motion, bool with_derivatives) {
  const CapturePose host = MoveToCapture(host_pose, host_motion);
  const CapturePose target = MoveToCapture(target_pose, target_motion);
  const Eigen::Matrix3d R_b_c = Eigen::Quaterniond(PoseBlockRotation(extrinsic)).toRotationMatrix();
  const Eigen::Vector3d p_b_c = PoseBlockPosition(extrinsic);

  const Eigen::Vector3d p_b_host = R_b_c * p_c_host + p_b_c;
  const Eigen::Vector3d p_w = host.R * p_b_host + host.p;
  const Eigen::Vector3d p_b_target = target.R.transpose() * (p_w - target.p);
  Transfer t;
  t.p_c_target = R_b_c.transpose() * (p_b_target - p_b_c);
  // Ceres evaluates each trial step without Jacobians: most of the cost below is then skipped.
  if (!with_derivatives) return t;

  // Right perturbation R -> R Exp(dtheta) moves R' to R' Exp(E^T dtheta) and p' by -R [v shift]x dtheta;
  // a change of td rotates R' about the body rate (exactly, the axis is fixed) and moves p' by R v.
  // With R' = R E and E [a]x E^T = [E a]x, both rotation blocks reduce to one skew matrix each:
  //   d p_w / d theta_host          = -R_host [E_host p_b_host + v_shift_host]x
  //   d p_b_target / d theta_target = E_target^T [E_target p_b_target + v_shift_target]x
  const Eigen::Matrix3d c_from_bt = R_b_c.transpose() * target.R.transpose();
  const Eigen::Matrix3d c_from_host_state = c_from_bt * host.R_state;  // host state body axes -> target camera
  t.d_host_pose.leftCols<3>() = c_from_bt;
  t.d_host_pose.rightCols<3>() = -c_from_host_state * Hat(host.E * p_b_host + host.v_shift);

  const Eigen::Matrix3d c_from_target_state = R_b_c.transpose() * target.E.transpose();
  t.d_target_pose.leftCols<3>() = -c_from_bt;
  t.d_target_pose.rightCols<3>() = c_from_target_state * Hat(target.E * p_b_target + target.v_shift);

  t.d_point_host = c_from_host_state * host.E * R_b_c;  // c_target_from_b_host * R_b_c
  t.d_extrinsic.leftCols<3>() = c_from_host_state * host.E - R_b_c.transpose();
  t.d_extrinsic.rightCols<3>() = Hat(t.p_c_target) - t.d_point_host * Hat(p_c_host);

  const Eigen::Vector3d dpw_dshift =
      host.R * host_motion.angular_rate_b.cross(p_b_host) + host.R_state * host_motion.velocity_b;
  const Eigen::Vector3d dpbt_dshift = target.R.transpose() * (dpw_dshift - target.R_state * target_motion.velocity_b) +
                                      p_b_target.cross(target_motion.angular_rate_b);
  t.d_shift = R_b_c.transpose() * dpbt_dshift;
  return t;
}

Projection Project(const Eigen::Vector3d& p_c) {
  const double inv_z = 1.0 / p_c.z();
  Projection out;
  out.uv = p_c.head<2>() * inv_z;
  out.d_point << inv_z, 0.0, -p_c.x() * inv_z * inv_z,  //
      0.0, inv_z, -p_c.y() * inv_z * inv_z;
  return out;
}

void WriteGeometryJacobians(const Eigen::Matrix<double, 2, 3>& d_residual_d_point, const Transfer& transfer,
                            double const* const* parameters, const Eigen::Vector3d& bearing_host, double rho,
                            double** jacobians) {
  using Jacobian2x7 = Eigen::Matrix<double, 2, 7, Eigen::RowMajor>;
  const Eigen::Matrix<double, 3, 6>* pose_jacobians[] = {&transfer.d_host_pose, &transfer.d_target_pose,
                                                          &transfer.d_extrinsic};
  for (int block = 0; block < 3; ++block) {
    if (jacobians[block] != nullptr) {
      // J_tangent * PoseManifold::AmbientJacobian, block by block (its position block is I).
      const Eigen::Matrix<double, 2, 6> tangent = d_residual_d_point * *pose_jacobians[block];
      Eigen::Map<Jacobian2x7> J{jacobians[block]};
      J.leftCols<3>() = tangent.leftCols<3>();
      J.rightCols<4>() = tangent.rightCols<3>() * PoseManifold::RotationAmbientJacobian(parameters[block]);
    }
  }
  if (jacobians[3] != nullptr) {
    Eigen::Map<Eigen::Vector2d>{jacobians[3]} =
        d_residual_d_point * transfer.d_point_host * (-bearing_host / (rho * rho));
  }
}

}  // namespace vio::backend_internal
