#pragma once
// The MSCKF's state and its one perturbation convention.
//
// Error state (every Jacobian of this library is with respect to these perturbations):
//   rotation R_w_b (IMU and clones):  R = R_hat Exp(dtheta)     (right, in the body frame)
//   rotation R_b_c (extrinsic):       R = R_hat Exp(dphi)       (right, in the camera frame;
//                                                              InitEstimate::R_b_c_covariance's too)
//   positions, velocity, biases, td, intrinsics: x = x_hat + dx
// The paper (Eckenhoff et al.) perturbs JPL's I_G R on the left, which is this same right
// perturbation of R_w_b; its eq. 28 therefore holds here (derived again in interpolation.cc).
//
// Layout of the error state (and of the covariance):
//   [ IMU: dtheta 0-2, dp_w_b 3-5, dv_w_b 6-8, dbg 9-11, dba 12-14 ]
//   [ per camera i, the blocks estimated online: extrinsic (dphi, dp_b_c), td_i, intrinsics ]
//   [ clones, oldest first: (dtheta, dp_w_b) each ]
// Clones are taken only at base-camera (camera 0) stamps: clone j is the IMU pose at IMU time
// t_cam_j + td_0 (the true td_0; the cloning Jacobian with respect to td_0 makes it so, eq. 12-13).
// Camera i's image stamped t_i (its own clock) was exposed at IMU time t_i + td_i, i.e. at
// base-camera stamp t_i + td_i - td_0, between two clones whose poses are interpolated (eq. 20-28).
// Here td_i is every camera's offset to the IMU (vio/core/time.h), not the paper's offset to the base
// camera, so the interpolated pose depends on td_i and on td_0 (with opposite signs).

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/camera.h"
#include "vio/core/se3.h"

namespace vio::msckf {

constexpr int kImuDim = 15;
constexpr int kImuTheta = 0;
constexpr int kImuP = 3;
constexpr int kImuV = 6;
constexpr int kImuBg = 9;
constexpr int kImuBa = 12;
constexpr int kCloneDim = 6;  ///< dtheta (0-2), dp (3-5)

/// The IMU navigation state at IMU time t (s).
struct ImuState {
  double t = 0.0;
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
};

/// A stochastic clone: the IMU pose at base-camera stamp t_cam.
struct Clone {
  double t_cam = 0.0;
  Pose T_w_b;
  /// The estimate when the clone was taken: the linearization point of its measurement Jacobians
  /// with first-estimate Jacobians.
  Pose T_w_b_first;
  int index = 0;  ///< first column of its block in the error state
};

/// Camera i: calibration estimate and where its online blocks are (-1: fixed).
struct CameraState {
  Pose T_b_c;
  double td = 0.0;
  std::unique_ptr<CameraModel> model;  ///< intrinsics estimate
  int extrinsic_index = -1;            ///< dphi (3), dp_b_c (3)
  int td_index = -1;
  int intrinsics_index = -1;  ///< model->num_params() columns, in camera.h's order
};

}  // namespace vio::msckf
