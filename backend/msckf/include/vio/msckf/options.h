#pragma once
// Options of the MSCKF backend (vio/msckf/msckf.h). YAML mapping: vio/io/options_msckf.h (section
// `msckf:`); commented defaults: configs/euroc_mono.yaml. Plain data.

#include "vio/core/status.h"

namespace vio {

struct MsckfOptions {
  // --- Window ---
  /// Stochastic clones kept (base-camera times); when one more is added the oldest is marginalized
  /// after the features it saw have been used. A track seen in this many clones is used at once.
  int max_clones = 11;

  // --- Calibration states (each switchable: false keeps the hand-off / configured value) ---
  bool estimate_extrinsic = true;   ///< T_b_ci of every camera
  bool estimate_td = true;          ///< td_i of every camera
  bool estimate_intrinsics = true;  ///< fx fy cx cy and distortion of every camera (raw-pixel model)

  // --- Measurements ---
  double pixel_sigma = 1.0;  ///< Std of a feature's pixel position (pixels).
  /// A feature is used when it has at least this many usable observations.
  int min_track_observations = 3;
  /// Probability of the chi-square gate of a feature's projected residual (Mahalanobis test).
  double chi2_probability = 0.95;
  /// Features used in one update, longest tracks first (<= 0: all).
  int max_features_per_update = 80;

  // --- Triangulation (Gauss-Newton on the anchored inverse depth) ---
  int triangulation_max_iterations = 10;
  /// Largest angle between the rays of a feature must be at least this (deg) to triangulate it.
  double min_triangulation_angle_deg = 0.5;
  double min_depth_m = 0.1;   ///< Points nearer than this to any observing camera are rejected.
  double max_depth_m = 60.0;  ///< ... and farther than this from the anchor camera.
  /// Points whose largest reprojection error after triangulation exceeds this (pixels) are rejected.
  double max_triangulation_error_px = 10.0;

  // --- Consistency ---
  /// First-estimate Jacobians (Huang, Mourikis & Roumeliotis): the transition matrices and the
  /// clones' measurement Jacobians use each state's first estimate, which keeps the four
  /// unobservable directions (global position, yaw) unobservable in the linearized filter.
  bool first_estimate_jacobians = true;

  // --- Initial uncertainty where the hand-off gives none (zero covariance) ---
  double initial_tilt_sigma_deg = 1.0;          ///< roll / pitch, when InitEstimate::gravity_covariance is 0
  double initial_yaw_sigma_deg = 0.1;           ///< unobservable: only a small gauge prior
  double initial_position_sigma_m = 0.01;       ///< unobservable: only a small gauge prior
  double initial_velocity_sigma_m_s = 0.1;      ///< the hand-off has no velocity covariance
  double initial_gyro_bias_sigma = 0.01;        ///< rad/s, when InitEstimate::bg_covariance is 0
  double initial_accel_bias_sigma = 0.1;        ///< m/s^2, when InitEstimate::ba_covariance is 0
  double extrinsic_rotation_sigma_deg = 1.0;    ///< when InitEstimate::R_b_c_covariance is 0
  double extrinsic_translation_sigma_m = 0.02;  ///< when InitEstimate::p_b_c_covariance is 0
  double td_sigma_s = 0.005;                    ///< when InitEstimate::td_variance is 0
  double focal_sigma_px = 5.0;                  ///< initial std of fx, fy
  double principal_point_sigma_px = 5.0;        ///< initial std of cx, cy
  double distortion_sigma = 0.01;               ///< initial std of each distortion coefficient

  // --- Zero-velocity update at a standstill (vio/msckf/zupt.h) ---
  /// A base frame is a standstill when the median pixel distance of camera 0's features between it
  /// and the previous base frame is below zupt_max_disparity_px and the zero-velocity measurement
  /// (v = 0, every IMU sample since the previous base frame reading bias and gravity) passes its
  /// chi-square gate. Then that measurement updates the filter, the frame is not cloned and its
  /// features are not stored (the window keeps the clones from before, which have parallax).
  bool zupt_enabled = true;
  double zupt_max_disparity_px = 0.5;  ///< median feature motion between base frames (pixels)
  int zupt_min_features = 10;          ///< features in both frames the disparity needs
  /// Probability of the chi-square gate of the whitened zero-velocity measurement.
  double zupt_chi2_probability = 0.99;
  double zupt_velocity_sigma_m_s = 0.01;  ///< std of "v_w_b = 0" (m/s)
  /// Multiplies the IMU's discrete white noise (sensors' ImuNoise) in the measurement's IMU rows.
  double zupt_imu_noise_scale = 1.0;

  // --- Failure detection ---
  /// Base frames in a row in which features were ready but none passed the gate (or none could be
  /// used while tracks existed) before the filter fails (too few tracks).
  int max_frames_without_update = 20;
  double max_gyro_bias = 1.0;   ///< rad/s, per |bg|
  double max_accel_bias = 2.5;  ///< m/s^2, per |ba|
  /// A gap between IMU samples longer than this (s) between two base frames fails the filter.
  double max_imu_gap_s = 0.05;

  /// Ranges of every field; the message names the failing one ("msckf.<field> ...").
  Status Validate() const;
};

}  // namespace vio
