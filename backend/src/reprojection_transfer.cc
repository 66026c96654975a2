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
                       const BodyMotion& target_motion) {
  const CapturePose host = MoveToCapture(host_pose, host_motion);
  const CapturePose target = MoveToCapture(target_pose, target_motion);
  const Eigen::Matrix3d R_b_c = Eigen::Quaterniond(PoseBlockRotation(extrinsic)).toRotationMatrix();
  const Eigen::Vector3d p_b_c = PoseBlockPosition(extrinsic);

  const Eigen::Vector3d p_b_host = R_b_c * p_c_host + p_b_c;
  const Eigen::Vector3d p_w = host.R * p_b_host + host.p;
  const Eigen::Vector3d p_b_target = target.R.transpose() * (p_w - target.p);
  Transfer t;
  t.p_c_target = R_b_c.transpose() * (p_b_target - p_b_c);

  // Right perturbation R -> R Exp(dtheta) moves R' to R' Exp(E^T dtheta) and p' by -R [v shift]x dtheta;
  // a change of td rotates R' about the body rate (exactly, the axis is fixed) and moves p' by R v.
  const Eigen::Matrix3d c_from_bt = R_b_c.transpose() * target.R.transpose();
  const Eigen::Matrix3d dpw_dtheta_host = -host.R * Hat(p_b_host) * host.E.transpose() - host.R_state * Hat(host.v_shift);
  t.d_host_pose << c_from_bt, c_from_bt * dpw_dtheta_host;

  const Eigen::Matrix3d dpbt_dtheta_target =
      Hat(p_b_target) * target.E.transpose() + target.E.transpose() * Hat(target.v_shift);
  t.d_target_pose << -c_from_bt, R_b_c.transpose() * dpbt_dtheta_target;

  const Eigen::Matrix3d c_target_from_b_host = c_from_bt * host.R;
  t.d_extrinsic << c_target_from_b_host - R_b_c.transpose(),
      -c_target_from_b_host * R_b_c * Hat(p_c_host) + Hat(t.p_c_target);
  t.d_point_host = c_target_from_b_host * R_b_c;

  const Eigen::Vector3d dpw_dshift =
      -host.R * Hat(p_b_host) * host_motion.angular_rate_b + host.R_state * host_motion.velocity_b;
  const Eigen::Vector3d dpbt_dshift = target.R.transpose() * (dpw_dshift - target.R_state * target_motion.velocity_b) +
                                      Hat(p_b_target) * target_motion.angular_rate_b;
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
      Eigen::Map<Jacobian2x7>{jacobians[block]} =
          d_residual_d_point * *pose_jacobians[block] * PoseManifold::AmbientJacobian(parameters[block]);
    }
  }
  if (jacobians[3] != nullptr) {
    Eigen::Map<Eigen::Vector2d>{jacobians[3]} =
        d_residual_d_point * transfer.d_point_host * (-bearing_host / (rho * rho));
  }
}

}  // namespace vio::backend_internal
