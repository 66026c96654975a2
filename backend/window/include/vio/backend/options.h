#pragma once
// Options of the sliding-window backend (YAML mapping: vio/io/options_backend.h, defaults in
// configs/euroc_mono.yaml). Plain data: no solver headers, so the YAML loader needs none.

#include <string>

#include "vio/core/status.h"

namespace vio {

/// Marginalization by the Schur complement (vio/backend/marginalization.h).
struct MarginalizationOptions {
  /// Eigenvalues of the Jacobi-scaled H_mm and H* at or below this fraction of their largest
  /// eigenvalue count as zero: excluded from the pseudo-inverse and from the prior's rows.
  double relative_eigenvalue_threshold = 1e-10;

  /// Threshold in (0, 1).
  Status Validate() const;
};

/// How a reprojection residual accounts for the time offset (see the two factor headers).
enum class ReprojectionModel {
  kImuInterpolation,  ///< Huang, Liu & Wan eq. 20: the body moves at its keyframe rates
  kFeatureVelocity,   ///< Qin & Shen: the observation moves along its image-plane velocity
};
/// "imu_interpolation" / "feature_velocity".
std::string ToString(ReprojectionModel model);
StatusOr<ReprojectionModel> ReprojectionModelFromString(const std::string& name);

/// Robust loss on the reprojection residuals (scaled in pixels by EstimatorOptions::loss_scale_px).
enum class RobustLoss { kHuber, kCauchy };
/// "huber" / "cauchy".
std::string ToString(RobustLoss loss);
StatusOr<RobustLoss> RobustLossFromString(const std::string& name);

/// The sliding-window estimator (vio/backend/estimator.h). Pixel values are converted to the
/// normalized image plane with the mean focal length of EstimatorSensors::cameras[0].
struct EstimatorOptions {
  // --- Window ---
  /// Keyframes kept in the window; the newest frame comes on top (window_size + 1 states at a solve).
  int window_size = 10;
  /// The second-newest frame is a keyframe when the mean motion of the features it shares with the
  /// third-newest is at least this (pixels) ... VINS-Mono uses 10 px; on the simulated circle
  /// (1.3 m/s, walls at ~3 m) that makes every frame a keyframe and the window spans 0.5 s, and
  /// 20 px halves the ATE and the calibration errors.
  double keyframe_parallax_px = 20.0;
  /// ... or when it shares fewer than this many features with the third-newest, or while the
  /// frames before it are weak (fewer than min_tracked_landmarks, see below).
  int keyframe_min_common_features = 20;
  /// When the second-newest state is not a keyframe, it is marginalized before the solve (its
  /// observations dropped, its IMU interval merged into the newest's) and only the newest state
  /// (pose, velocity, biases) is refined, against the keyframe before it, with the window, the
  /// landmarks and the calibration held fixed; the whole window is solved only for frames that
  /// follow a keyframe (46 % of them on the simulated circle). false: every frame solves the
  /// whole window and the keyframe decision follows the solve, as in VINS-Mono. Measured
  /// (README, "Speed on one core"): processor time per frame -18 % (paired runs), ATE +5 % over
  /// 12 simulated seeds and -8 % / -2 % on the real-IMU V1_02 / V1_01 hybrids.
  bool motion_only_non_keyframes = true;

  // --- Calibration blocks ---
  bool estimate_extrinsic = true;  ///< false: T_b_c stays at the initializer's value
  bool estimate_td = true;         ///< false: td stays at the initializer's value
  ReprojectionModel reprojection_model = ReprojectionModel::kImuInterpolation;
  /// Start() puts a Gaussian prior on T_b_c and td from the initializer's covariances
  /// (InitEstimate::p_b_c_covariance, R_b_c_covariance, td_variance; zero ones add nothing), so
  /// the first, short window cannot pull a well-initialized calibration away.
  bool calibration_prior_from_initializer = true;

  // --- Landmarks ---
  /// A landmark enters the optimization once it is triangulated and seen in this many states.
  int min_observations = 3;
  /// Largest angle between the rays of a landmark needed to triangulate it (deg).
  double min_triangulation_angle_deg = 1.0;
  double min_depth_m = 0.1;   ///< Landmarks nearer than this to their host camera are dropped.
  double max_depth_m = 50.0;  ///< ... and farther than this.
  /// Landmarks in one solve, longest tracks first (<= 0: all).
  int max_landmarks = 200;

  // --- Measurement model ---
  double pixel_sigma = 1.0;  ///< Std of a feature position (pixels): weight of the reprojections.
  RobustLoss robust_loss = RobustLoss::kHuber;
  double loss_scale_px = 2.0;  ///< Residuals beyond this (pixels) are down-weighted.
  /// After each solve, observations with a reprojection error above this (pixels) are removed.
  double outlier_threshold_px = 3.0;

  // --- Solver ---
  int max_num_iterations = 8;
  /// Wall-clock cap of one solve (s); 0: none. A safety bound for real-time use: the iteration
  /// limit bounds a normal solve (p99 28 ms on one idle core), so the cap binds only when the
  /// machine is loaded, and then the estimate depends on the load. Runs are bit-reproducible
  /// only while it does not bind; 0 makes them so whatever the load, at the price of solves of
  /// unbounded duration under load.
  double max_solver_time_s = 0.1;
  /// A solve stops when an iteration lowers the cost by less than this fraction. The window is
  /// warm-started, so one or two iterations reach the noise level; later ones mostly wander along
  /// the unobservable yaw / position directions.
  double function_tolerance = 1e-3;
  /// Ceres threads per solve. Above 1, Ceres sums the residual blocks' contributions in the order
  /// its threads happen to finish, so runs are no longer guaranteed bit-identical.
  int num_threads = 1;
  /// After each solve, the covariance of the newest pose (EstimatorFrameOutput::pose_covariance,
  /// [dtheta, dp] as vio/core/estimator_interface.h defines it) from the solved window problem,
  /// marginalization prior included (vio::MarginalCovariance, the landmarks eliminated first). It
  /// is conditional on the window's gauge: the oldest state's position and yaw, which the window
  /// holds fixed, so it does not grow with the drift accumulated before the window. Costs
  /// processor time at every frame (README, "Embedding"); the estimate itself does not change.
  bool pose_covariance = false;
  /// Preintegrations are re-integrated when a bias moves this far from their linearization point.
  double reintegrate_gyro_bias_change = 1e-2;   ///< rad/s
  double reintegrate_accel_bias_change = 1e-1;  ///< m/s^2

  // --- Failure detection ---
  /// Fewer landmarks of the optimization seen in the newest frame than this counts as a weak frame;
  /// more than max_weak_frames weak frames in a row fail the estimator (too few tracks).
  int min_tracked_landmarks = 15;
  int max_weak_frames = 3;
  double max_gyro_bias = 1.0;   ///< rad/s, per |bg|
  double max_accel_bias = 2.5;  ///< m/s^2, per |ba|
  /// Largest change of the previous newest state in one solve (its estimate before and after).
  double max_position_jump_m = 1.0;
  double max_rotation_jump_deg = 30.0;
  double max_velocity_jump_m_s = 2.0;
  /// IMU sample intervals longer than this (s) are gaps (readings lost). A gap of at most
  /// max_bridged_imu_gap_s between two states is bridged: the readings across it are the linear
  /// interpolation of the samples around it, integrated with the gap noise below (ImuGapNoise), so
  /// the IMU factor across the gap is weak and vision carries the state. A longer gap fails the
  /// estimator (EstimatorFailure::kImuGap); Start() refuses any gap within the initializer's window.
  double max_imu_gap_s = 0.05;
  /// Longest gap bridged (s), >= max_imu_gap_s (equal: no bridging, every gap fails).
  double max_bridged_imu_gap_s = 0.5;
  /// White-noise densities assumed for the interpolated readings inside a gap: how far the motion
  /// may depart from the interpolation. On EuRoC-like flight (rates changing by ~1 rad/s and
  /// accelerations by ~1-2 m/s^2 within 0.5 s) 0.2 rad/s/sqrt(Hz) and 1 m/s^2/sqrt(Hz) give 8 deg and
  /// 0.7 m/s of 1-sigma uncertainty over a 0.5 s gap.
  double imu_gap_gyro_noise_density = 0.2;   ///< rad/s/sqrt(Hz)
  double imu_gap_accel_noise_density = 1.0;  ///< m/s^2/sqrt(Hz)

  /// Ranges of every field; the message names the failing one.
  Status Validate() const;
};

struct BackendOptions {
  MarginalizationOptions marginalization;
  EstimatorOptions estimator;

  /// Every nested option valid; the message names the failing field.
  Status Validate() const;
};

}  // namespace vio
