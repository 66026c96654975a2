#pragma once
// Options of the staged visual-inertial initializer (vio/initializer/initializer.h).
//
// Pixel thresholds are converted to normalized image units with the focal length given in
// InitializerSensors, so one set of defaults suits any camera. Defaults suit a 20 Hz camera and a
// 200 Hz IMU (EuRoC, Huang et al.'s simulation).

#include <string>

#include "vio/core/status.h"

namespace vio {

/// What is known about the camera-IMU extrinsic T_b_c before initialization (VINS-Mono's
/// estimate_extrinsic 0 / 1 / 2).
enum class ExtrinsicMode {
  kKnown,         ///< T_b_c is fixed to the given value.
  kInitialGuess,  ///< The given T_b_c seeds the estimate; rotation and translation are refined.
  kUnknown,       ///< No prior: rotation from the linear quaternion system, translation from stage 2.
};

/// Whether the camera-IMU time offset td is estimated or fixed to the given value.
enum class TimeOffsetMode { kFixed, kEstimate };

/// "known" / "initial_guess" / "unknown"; "fixed" / "estimate" (as written in configs).
std::string ToString(ExtrinsicMode mode);
StatusOr<ExtrinsicMode> ExtrinsicModeFromString(const std::string& name);
std::string ToString(TimeOffsetMode mode);
StatusOr<TimeOffsetMode> TimeOffsetModeFromString(const std::string& name);

/// Which frames enter the window and how large it may grow.
struct KeyframeOptions {
  /// A frame becomes a keyframe when the mean feature displacement since the last keyframe
  /// reaches this (pixels). Larger than a tracker's keyframe threshold: the extrinsic translation
  /// is observed through the angular acceleration over keyframe triplets, which needs spacing.
  double min_parallax_px = 50.0;
  /// ... or when fewer than this many features are tracked since the last keyframe.
  int min_tracked_features = 40;
  /// ... or when this much time passed since the last keyframe (seconds): bounds the IMU
  /// preintegration intervals while hovering.
  double max_interval_s = 0.5;
  /// Window cap (keyframes); the oldest keyframe leaves when a new one would exceed it.
  int max_keyframes = 25;
  /// Attempts start once the window holds this many keyframes (Huang et al. use 10; the
  /// scale/gravity/translation system needs at least 5).
  int min_keyframes = 10;

  Status Validate() const;
};

/// Stage 0: vision-only structure from motion over the window.
struct SfmOptions {
  /// Features common to the two frames of the five-point pair and seen by PnP.
  int min_common_features = 30;
  /// Mean parallax required between the two frames of the five-point pair (pixels).
  double min_pair_parallax_px = 40.0;
  /// Five-point RANSAC: point-to-epipolar-line threshold (pixels) and confidence.
  double ransac_threshold_px = 2.0;
  double ransac_confidence = 0.999;
  /// A triangulated point is kept when seen under at least this angle (degrees).
  double min_triangulation_angle_deg = 1.0;
  /// Observations reprojecting farther than this after bundle adjustment are dropped, and the
  /// PnP RANSAC inlier threshold (pixels).
  double max_reprojection_error_px = 3.0;
  /// Keyframes registered by PnP need this many 2D-3D inliers.
  int min_pnp_inliers = 15;
  int bundle_adjustment_iterations = 10;
  /// Longest tracks first, a track enters the SfM while one of its keyframes has fewer than this
  /// many: bounds the cost per attempt and keeps every keyframe covered.
  int max_tracks_per_keyframe = 100;

  Status Validate() const;
};

/// Stage 1: extrinsic rotation, time offset and gyroscope bias from rotations.
struct GyroAlignmentOptions {
  /// Yang & Shen's termination: the second-smallest singular value of the stacked quaternion
  /// system must exceed this (rotation excitation; dimensionless, grows with rotation and pairs).
  double min_rotation_excitation = 0.05;
  /// Residual angle above which a pair is down-weighted by 1/r in the linear system (degrees).
  double robust_threshold_deg = 1.0;
  /// Standard deviation of a keyframe-to-keyframe camera rotation from the SfM (radians); added to
  /// the gyro preintegration covariance so that both error sources weigh the residual.
  double camera_rotation_sigma_rad = 2e-3;
  /// Huang et al. VI-D: when the estimated time-offset increment exceeds this, the camera stamps are
  /// compensated by it and the window is re-aligned at the shifted stamps (seconds). Huang et al.
  /// use the IMU period; a smaller value only costs re-preintegration.
  double td_compensation_threshold_s = 1e-3;
  /// Compensation rounds before the time offset is declared not converged.
  int max_td_compensations = 10;
  /// Time offsets beyond this magnitude are implausible (seconds).
  double max_abs_td_s = 0.5;
  /// Gyro-bias estimates beyond this magnitude are implausible (rad/s).
  double max_gyro_bias_rad_s = 0.5;
  /// Whitened rotation residual (unitless) where the Huber loss starts (the alignment's and the
  /// joint adjustment's rotation residuals).
  double huber_threshold = 3.0;
  int max_iterations = 30;
  /// Joint visual-gyroscope bundle adjustment after the alignment (RefineWithVisualGyroscope):
  /// solver iterations, 0 = off.
  int joint_refinement_iterations = 5;
  /// The feature noise of that adjustment is estimated from the SfM's residuals (robustly, the
  /// tracks have heavy tails); this is its lower bound (pixels).
  double min_feature_sigma_px = 0.1;
  /// Scale of the Cauchy loss on that adjustment's whitened reprojection residuals (unitless).
  /// Its own parameter: it used to borrow huber_threshold, whose default it keeps.
  double joint_reprojection_loss_scale = 3.0;

  Status Validate() const;
};

/// Stages 2 and 3: scale, gravity, extrinsic translation and accelerometer bias from positions.
struct InertialAlignmentOptions {
  /// Gravity magnitude of the world (m/s^2) imposed in stage 3.
  double gravity_magnitude = 9.81;
  /// Stage 2's unconstrained gravity must be within this of gravity_magnitude (m/s^2).
  double max_gravity_magnitude_error = 1.0;
  /// Outlier down-weighting of keyframe triplets (Huber on the whitened residual, unitless).
  double huber_threshold = 2.5;
  int reweighting_iterations = 3;
  /// Stage 3 re-linearizes gravity this many times.
  int refinement_iterations = 3;
  /// Yang & Shen's termination: the largest standard deviation of the extrinsic translation must
  /// be below this (metres).
  double max_translation_sigma_m = 0.02;
  /// Relative standard deviation of the scale that is still accepted.
  double max_scale_relative_sigma = 0.02;
  /// Largest standard deviation of the stage-3 gravity direction (tilt) still accepted (deg);
  /// 0 = no gate. Over a short moving start gravity and the accelerometer bias trade off, and the
  /// direction can be degrees off while translation and scale already pass their gates.
  double max_gravity_sigma_deg = 0.0;
  /// Accelerometer-bias estimates beyond this magnitude are implausible (m/s^2).
  double max_accel_bias = 0.5;
  /// Standard deviation (m/s^2 per axis) of a zero-mean prior on the accelerometer bias in stage 3;
  /// 0 = none. Over the 1.5-3 s a moving start gives, gravity and the bias trade off (1 deg of
  /// gravity tilt is 0.17 m/s^2); a real IMU's bias is known to be small, and the prior keeps the
  /// pair from drifting together.
  double accel_bias_prior_sigma = 0.0;
  /// Standard deviation of an up-to-scale SfM camera position relative to the window's extent
  /// (unitless); enters the triplet weights together with the IMU preintegration covariance.
  double camera_position_sigma_relative = 1e-3;

  Status Validate() const;
};

/// When successive attempts agree well enough to hand over.
struct ConvergenceOptions {
  /// Consecutive accepted attempts that must agree (1 = accept the first one).
  int stable_attempts = 2;
  double max_rotation_change_deg = 0.3;
  double max_translation_change_m = 0.02;
  double max_td_change_s = 1e-3;
  double max_scale_change_relative = 0.02;
  /// Data time (seconds) of trying after which the initializer gives up (status kFailed) instead of
  /// waiting for more excitation, counted from the first frame or the last static one: standing on
  /// the pad longer than this does not fail the take-off; <= 0 waits forever.
  double max_data_time_s = 0.0;
  /// After an attempt fails a sigma gate (translation, scale or gravity tilt) by the ratio r of the
  /// sigma to its gate, the next floor(this * log2(r)) keyframes get no attempt: 3 skipped at 14x
  /// the gate, none within 2x. An attempt costs 40-120 ms and, on a moving start, the sigma falls by
  /// about a quarter per keyframe, so the skipped keyframes stay well below those the gate still
  /// needs. 0 = attempt at every keyframe.
  double skipped_keyframes_per_sigma_doubling = 1.0;

  Status Validate() const;
};

/// Static start: a platform standing still (e.g. a drone on its pad).
struct StaticStartOptions {
  bool enabled = true;
  /// Stillness is judged over this much recent data (seconds).
  double window_s = 1.0;
  /// Per-axis standard deviations of the raw IMU over the window below which it is still
  /// (rad/s, m/s^2); loose enough for rotor vibration.
  double max_gyro_std = 0.05;
  double max_accel_std = 0.8;
  /// Image motion over the window below which the images are still (pixels): the RMS displacement
  /// of the motion field fitted to the common features, less what feature noise explains
  /// (MeasureImageMotion, vio/initializer/image_motion.h), so pixel noise does not count as motion.
  double max_parallax_px = 1.5;
  /// Standard deviation (rad/s) of the static gyro-bias estimate used as a prior in stage 1;
  /// it covers bias drift between the static period and the motion.
  double gyro_bias_prior_sigma = 5e-3;
  /// Standard deviation (rad) of the static gravity direction used as a prior in stages 2 and 3:
  /// the accelerometer bias tilts it (0.2 m/s^2 ~ 0.02 rad).
  double gravity_prior_sigma_rad = 0.03;
  /// The priors apply when motion starts within this time after the static period (s).
  double prior_validity_s = 5.0;

  Status Validate() const;
};

struct InitializerOptions {
  ExtrinsicMode extrinsic_mode = ExtrinsicMode::kUnknown;
  TimeOffsetMode td_mode = TimeOffsetMode::kEstimate;
  KeyframeOptions keyframes;
  SfmOptions sfm;
  GyroAlignmentOptions gyro;
  InertialAlignmentOptions inertial;
  ConvergenceOptions convergence;
  StaticStartOptions static_start;

  /// Every field in range; the message names the offending field.
  Status Validate() const;
};

}  // namespace vio
