#include "reprojection_transfer.h"

#include <algorithm>

#include <Eigen/Geometry>

#include "vio/backend/parameter_blocks.h"
#include "vio/backend/pose_manifold.h"
#include "vio/core/so3.h"

namespace vio::backend_internal {
namespace {

// M Hat(a), row by row: m^T Hat(a) = (m x a)^T.
Eigen::Matrix<double, 2, 3> RowsTimesHat(const Eigen::Matrix<double, 2, 3>& m, const Eigen::Vector3d& a) {
  Eigen::Matrix<double, 2, 3> out;
  out.row(0) = m.row(0).transpose().cross(a).transpose();
  out.row(1) = m.row(1).transpose().cross(a).transpose();
  return out;
}

}  // namespace

BodyMotion MotionOf(const InterpolatedObservation& obs, double td) {
  BodyMotion motion;
  motion.angular_rate_b = obs.angular_rate_b;
  motion.velocity_b = obs.velocity_b;
  motion.shift = td - obs.td_ref;
  return motion;
}

CapturePose MoveToCapture(const double* pose, const BodyMotion& motion) {
  CapturePose c;
  c.R_state = Eigen::Quaterniond(PoseBlockRotation(pose)).toRotationMatrix();
  c.E = so3::Exp(motion.angular_rate_b * motion.shift);
  c.v_shift = motion.velocity_b * motion.shift;
  c.p = Eigen::Vector3d(PoseBlockPosition(pose)) + c.R_state * c.v_shift;
  return c;
}

bool CapturePoseCache::Matches(const double* pose, const BodyMotion& motion) const {
  for (int i = 0; i < kPoseBlockSize; ++i) {
    if (pose_[i] != pose[i]) return false;
  }
  return motion_.shift == motion.shift && motion_.angular_rate_b == motion.angular_rate_b &&
         motion_.velocity_b == motion.velocity_b;
}

void CapturePoseCache::Update(const double* pose, const BodyMotion& motion) {
  if (valid_ && Matches(pose, motion)) return;
  std::copy(pose, pose + kPoseBlockSize, pose_);
  motion_ = motion;
  capture_ = MoveToCapture(pose, motion);
  valid_ = true;
}

const CapturePose* CapturePoseCache::Find(const double* pose, const BodyMotion& motion) const {
  return valid_ && Matches(pose, motion) ? &capture_ : nullptr;
}

Transfer TransferPoint(const CapturePose& host, const CapturePose& target, const double* extrinsic,
                       const Eigen::Vector3d& p_c_host) {
  Transfer t;
  t.host = &host;
  t.target = &target;
  t.R_b_c = Eigen::Quaterniond(PoseBlockRotation(extrinsic)).toRotationMatrix();
  const Eigen::Vector3d p_b_c = PoseBlockPosition(extrinsic);

  t.p_c_host = p_c_host;
  t.p_b_host = t.R_b_c * p_c_host + p_b_c;
  // R' = R E is applied as R (E x) throughout: no 3x3 product on the way.
  const Eigen::Vector3d p_w = host.R_state * (host.E * t.p_b_host) + host.p;
  t.p_b_target = target.E.transpose() * (target.R_state.transpose() * (p_w - target.p));
  t.p_c_target = t.R_b_c.transpose() * (t.p_b_target - p_b_c);
  return t;
}

TransferJacobians DifferentiateTransfer(const Eigen::Matrix<double, 2, 3>& d_residual_d_point, const Transfer& t,
                                        const BodyMotion& host_motion, const BodyMotion& target_motion) {
  // Right perturbation R -> R Exp(dtheta) moves R' to R' Exp(E^T dtheta) and p' by -R [v shift]x dtheta;
  // a change of td rotates R' about the body rate (exactly, the axis is fixed) and moves p' by R v.
  // With R' = R E and E [a]x E^T = [E a]x, both rotation blocks reduce to one skew matrix each:
  //   d p_w / d theta_host          = -R_host [E_host p_b_host + v_shift_host]x
  //   d p_b_target / d theta_target = E_target^T [E_target p_b_target + v_shift_target]x
  // Each row below is d r / d(some intermediate point):
  const Eigen::Matrix<double, 2, 3>& P = d_residual_d_point;                      // p_c_target
  const Eigen::Matrix<double, 2, 3> A = P * t.R_b_c.transpose();                  // p_b_target
  const Eigen::Matrix<double, 2, 3> A_state = A * t.target->E.transpose();        // target state body
  const Eigen::Matrix<double, 2, 3> B = A_state * t.target->R_state.transpose();  // p_w
  const Eigen::Matrix<double, 2, 3> C = B * t.host->R_state;                      // host state body
  const Eigen::Matrix<double, 2, 3> C_capture = C * t.host->E;                    // host capture body

  TransferJacobians d;
  d.host_pose.leftCols<3>() = B;
  d.host_pose.rightCols<3>() = -RowsTimesHat(C, t.host->E * t.p_b_host + t.host->v_shift);
  d.target_pose.leftCols<3>() = -B;
  d.target_pose.rightCols<3>() = RowsTimesHat(A_state, t.target->E * t.p_b_target + t.target->v_shift);

  d.point_host = C_capture * t.R_b_c;
  d.extrinsic.leftCols<3>() = C_capture - A;
  d.extrinsic.rightCols<3>() = RowsTimesHat(P, t.p_c_target) - RowsTimesHat(d.point_host, t.p_c_host);

  const Eigen::Vector3d dpw_dshift = t.host->R_state * (t.host->E * host_motion.angular_rate_b.cross(t.p_b_host)) +
                                     t.host->R_state * host_motion.velocity_b;
  d.shift = B * (dpw_dshift - t.target->R_state * target_motion.velocity_b) +
            A * t.p_b_target.cross(target_motion.angular_rate_b);
  return d;
}

Projection Project(const Eigen::Vector3d& p_c) {
  const double inv_z = 1.0 / p_c.z();
  Projection out;
  out.uv = p_c.head<2>() * inv_z;
  out.d_point << inv_z, 0.0, -p_c.x() * inv_z * inv_z,  //
      0.0, inv_z, -p_c.y() * inv_z * inv_z;
  return out;
}

void WriteGeometryJacobians(const TransferJacobians& d, double const* const* parameters,
                            const Eigen::Vector3d& bearing_host, double rho, double** jacobians) {
  using Jacobian2x7 = Eigen::Matrix<double, 2, 7, Eigen::RowMajor>;
  const Eigen::Matrix<double, 2, 6>* tangents[] = {&d.host_pose, &d.target_pose, &d.extrinsic};
  for (int block = 0; block < 3; ++block) {
    if (jacobians[block] != nullptr) {
      // J_tangent * PoseManifold::AmbientJacobian, block by block (its position block is I).
      Eigen::Map<Jacobian2x7> J{jacobians[block]};
      J.leftCols<3>() = tangents[block]->leftCols<3>();
      J.rightCols<4>() = tangents[block]->rightCols<3>() * PoseManifold::RotationAmbientJacobian(parameters[block]);
    }
  }
  if (jacobians[3] != nullptr) {
    Eigen::Map<Eigen::Vector2d>{jacobians[3]} = d.point_host * (-bearing_host / (rho * rho));
  }
}

}  // namespace vio::backend_internal
