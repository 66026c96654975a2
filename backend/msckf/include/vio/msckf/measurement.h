#pragma once
// The raw-pixel measurement of a world point by camera i (Eckenhoff et al. eq. 14-16):
//   p_b = R_w_b^T (p_w - p_w_b),  p_c = R_b_c^T (p_b - p_b_c),  uv = w_i(Pi(p_c), zeta_i),
// w_i being the camera's projection with distortion (vio/core/camera.h), so that the intrinsics
// zeta_i are estimable. Jacobians in the convention of vio/msckf/state.h.

#include <Eigen/Core>

#include "vio/core/camera.h"
#include "vio/core/se3.h"
#include "vio/msckf/interpolation.h"

namespace vio::msckf {

/// Jacobians of the pixel.
struct ProjectionJacobians {
  Eigen::Matrix<double, 2, 6> d_pose;                     ///< w.r.t. [dtheta, dp_w_b] of T_w_b
  Eigen::Matrix<double, 2, 6> d_extrinsic;                ///< w.r.t. [dphi, dp_b_c] of T_b_c
  Eigen::Matrix<double, 2, 3> d_point;                    ///< w.r.t. p_w
  Eigen::Matrix<double, 2, Eigen::Dynamic> d_intrinsics;  ///< w.r.t. the camera's parameters
};

/// Projects p_w; false when the camera model cannot (behind the camera, outside its domain).
bool ProjectPoint(const Pose& T_w_b, const Pose& T_b_c, const CameraModel& camera, const Eigen::Vector3d& p_w,
                  Eigen::Vector2d* uv, ProjectionJacobians* jacobians);

/// Jacobians of the pixel of a non-base camera, whose pose at exposure is interpolated between
/// the bounding clones at base-camera stamps t_1 < t_2 (vio/msckf/interpolation.h) with
/// lambda = (t_i + td_i - td_0 - t_1) / (t_2 - t_1).
struct InterpolatedProjectionJacobians {
  Eigen::Matrix<double, 2, 6> d_clone_1;             ///< w.r.t. [dtheta_1, dp_1]
  Eigen::Matrix<double, 2, 6> d_clone_2;             ///< w.r.t. [dtheta_2, dp_2]
  Eigen::Vector2d d_td_i = Eigen::Vector2d::Zero();  ///< w.r.t. the camera's td (the base td_0: -d_td_i)
  ProjectionJacobians projection;  ///< d_extrinsic, d_point, d_intrinsics (d_pose: of the interpolated pose)
};

/// Projects p_w from the pose interpolated at `lambda` between T_w_1 and T_w_2, `interval` =
/// t_2 - t_1 (s) apart; false when the camera model cannot.
bool ProjectInterpolated(const Pose& T_w_1, const Pose& T_w_2, double lambda, double interval, const Pose& T_b_c,
                         const CameraModel& camera, const Eigen::Vector3d& p_w, Eigen::Vector2d* uv,
                         InterpolatedProjectionJacobians* jacobians);

}  // namespace vio::msckf
