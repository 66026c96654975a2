#pragma once
// The initializer's hand-off to an estimator (vio/core/estimator_interface.h): the keyframes'
// states in a gravity-aligned world, the calibration and the triangulated landmarks, with their
// uncertainties. Frames and time as in vio/initializer/types.h: w is gravity-aligned (z up), b the
// IMU body, c the camera; keyframes carry camera-clock stamps, their IMU time is t_cam + td.

#include <map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/se3.h"
#include "vio/core/tracked_frame.h"

namespace vio {

/// A keyframe's body state in the gravity-aligned world w at IMU time t_cam + td.
struct KeyframeState {
  double t_cam = 0.0;  ///< s, camera clock
  Pose T_w_b;
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();  ///< m/s
};

struct InitEstimate {
  Pose T_b_c;                                                  ///< Camera in body (translation in metres).
  double td = 0.0;                                             ///< s
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();                ///< rad/s
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();                ///< m/s^2
  double scale = 0.0;                                          ///< metres per SfM unit
  Eigen::Vector3d g_c0 = Eigen::Vector3d::Zero();              ///< Gravity in the first keyframe's camera frame.
  Eigen::Quaterniond q_w_c0 = Eigen::Quaterniond::Identity();  ///< c0 into the gravity-aligned world.
  std::vector<KeyframeState> keyframes;
  std::map<FeatureId, Eigen::Vector3d> points_w;  ///< Triangulated, metric, in w.

  // Uncertainties (zero where a quantity was fixed).
  Eigen::Matrix3d R_b_c_covariance = Eigen::Matrix3d::Zero();  ///< rad^2, R_b_c Exp(phi)
  double td_variance = 0.0;                                    ///< s^2
  Eigen::Matrix3d bg_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d p_b_c_covariance = Eigen::Matrix3d::Zero();  ///< m^2
  double scale_relative_sigma = 0.0;
  Eigen::Matrix2d gravity_covariance = Eigen::Matrix2d::Zero();  ///< rad^2, tilt perturbation
  Eigen::Matrix3d ba_covariance = Eigen::Matrix3d::Zero();

  // Diagnostics.
  double rotation_excitation = 0.0;  ///< Yang & Shen's sigma_R^min2.
  int td_compensations = 0;
  double sfm_reprojection_rms_px = 0.0;
  double gravity_magnitude_stage2 = 0.0;
};

}  // namespace vio
