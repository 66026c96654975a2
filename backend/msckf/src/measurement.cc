#include "vio/msckf/measurement.h"

#include "vio/core/so3.h"

namespace vio::msckf {

// p_b = R_w_b^T (p_w - p_w_b): under R_w_b Exp(dtheta), p_b -> Exp(-dtheta) p_b = p_b + [p_b]x dtheta;
// d p_b / d p_w_b = -R_w_b^T, d p_b / d p_w = R_w_b^T. Likewise p_c = R_b_c^T (p_b - p_b_c) gives
// [p_c]x for dphi and -R_b_c^T for dp_b_c.
bool ProjectPoint(const Pose& T_w_b, const Pose& T_b_c, const CameraModel& camera, const Eigen::Vector3d& p_w,
                  Eigen::Vector2d* uv, ProjectionJacobians* jacobians) {
  const Eigen::Matrix3d R_b_w = T_w_b.R().transpose();
  const Eigen::Matrix3d R_c_b = T_b_c.R().transpose();
  const Eigen::Vector3d p_b = R_b_w * (p_w - T_w_b.p());
  const Eigen::Vector3d p_c = R_c_b * (p_b - T_b_c.p());
  if (jacobians == nullptr) return camera.Project(p_c, uv);
  CameraModel::Jacobian2x3 d_uv_d_pc;
  if (!camera.Project(p_c, uv, &d_uv_d_pc, &jacobians->d_intrinsics)) return false;
  const Eigen::Matrix<double, 2, 3> d_uv_d_pb = d_uv_d_pc * R_c_b;
  jacobians->d_pose.leftCols<3>() = d_uv_d_pb * Hat(p_b);
  jacobians->d_pose.rightCols<3>() = -d_uv_d_pb * R_b_w;
  jacobians->d_extrinsic.leftCols<3>() = d_uv_d_pc * Hat(p_c);
  jacobians->d_extrinsic.rightCols<3>() = -d_uv_d_pb;
  jacobians->d_point = d_uv_d_pb * R_b_w;
  return true;
}

bool ProjectInterpolated(const Pose& T_w_1, const Pose& T_w_2, double lambda, double interval, const Pose& T_b_c,
                         const CameraModel& camera, const Eigen::Vector3d& p_w, Eigen::Vector2d* uv,
                         InterpolatedProjectionJacobians* jacobians) {
  if (jacobians == nullptr)
    return ProjectPoint(InterpolatePose(T_w_1, T_w_2, lambda, nullptr), T_b_c, camera, p_w, uv, nullptr);
  InterpolationJacobians interp;
  const Pose T_w_k = InterpolatePose(T_w_1, T_w_2, lambda, &interp);
  ProjectionJacobians& J = jacobians->projection;
  if (!ProjectPoint(T_w_k, T_b_c, camera, p_w, uv, &J)) return false;
  jacobians->d_clone_1 = J.d_pose * interp.d_k_d_1;
  jacobians->d_clone_2 = J.d_pose * interp.d_k_d_2;
  jacobians->d_td_i = J.d_pose * interp.d_k_d_lambda / interval;
  return true;
}

}  // namespace vio::msckf
