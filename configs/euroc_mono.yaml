# Default configuration of the whole estimator for EuRoC monocular (cam0 + imu0, 752x480, 20 Hz).
# Load with vio::io::LoadPipelineOptions (tools/io/include/vio/io/options_pipeline.h) or pass it as
# --config to the tools. Every key is optional (absent = the default written here); unknown keys are
# errors naming file, line and key. Sensor calibration is not here: it comes from the dataset's
# sensor.yaml files (or is estimated online).

# Estimator after the initializer (vio::PipelineOptions::estimator): window = the Ceres sliding
# window (monocular: camera 0 only; its options are the `backend:` section below) | msckf = the
# multi-camera MSCKF (backend/msckf; its options are the `msckf:` section below). vio_run's
# --backend overrides this key.
estimator: window

# Visual frontend (vio::FrontendOptions): per-camera KLT tracking. Defaults suit EuRoC
# (752x480, 20 Hz). Every key is optional; unknown keys are errors.
frontend:
  # --- Detection: Shi-Tomasi corners on a grid with a minimum-distance mask ---
  max_features: 150          # features kept per frame; new corners only refill up to this
  min_distance_px: 30.0      # no two features closer than this; older tracks win
  grid_cols: 8               # coverage grid: each cell first gets ceil(max_features / cells)
  grid_rows: 5
  quality_level: 0.001       # ignore corners weaker than this fraction of the strongest
  corner_block_size: 3       # structure-tensor window (odd, pixels at the detection level)
  detection_level: 1         # pyramid level for detection (0 = full resolution; 1 is 4x cheaper)
  border_px: 2.0             # drop features this close to the image edge
  subpixel_refinement: true  # cornerSubPix on new corners

  # --- Tracking: pyramidal Lucas-Kanade with a forward-backward check ---
  pyramid_levels: 3          # levels above full resolution (0 = none)
  window_size_px: 13         # LK window side (odd), at every level
  max_iterations: 10
  convergence_eps_px: 0.05   # LK stops below this update (coarse: affine_refinement finishes; else 0.01)
  fb_threshold_px: 0.5       # max distance after tracking forward and back
  use_rotation_prediction: true  # seed LK with the gyro rotation when given

  # --- Drift-free refinement: affine LK of each track's reference patch after the KLT step ---
  affine_refinement: true    # keeps tracks on their scene point over their whole life
  affine_half_window_px: 9   # reference patch reaches this far from the track (pixels)
  affine_patch_stride_px: 1  # patch sample spacing (2: a quarter of the cost, twice the error)
  affine_max_distortion: 0.5 # re-anchor the reference when |A - I| (Frobenius) exceeds this
  affine_max_residual: 0.5   # alignment fails above this RMS residual / patch std; keep KLT, re-anchor

  # --- Outliers: RANSAC fundamental matrix on undistorted normalized coordinates ---
  ransac_enabled: true
  ransac_threshold_px: 1.0   # point-to-epipolar-line distance, divided by the mean focal length
  ransac_confidence: 0.99

  # --- Photometric pre-processing ---
  clahe_enabled: false       # turn on for dark or changing exposure
  clahe_clip_limit: 3.0
  clahe_tiles: 8             # tiles per image side

  # --- Robustness ---
  max_frame_gap_s: 0.5       # a larger gap between frames resets the tracks

# Staged visual-inertial initializer (vio::InitializerOptions); every value below is the default.
# Pixel thresholds are converted with the camera's focal length.
initializer:
  extrinsic_mode: unknown      # known | initial_guess | unknown (camera-IMU T_b_c)
  td_mode: estimate            # estimate | fixed (camera-IMU time offset)
  keyframes:
    min_parallax_px: 50.0      # mean feature motion since the last keyframe that makes a new one
    min_tracked_features: 40   # fewer features in common with the last keyframe also makes one
    max_interval_s: 0.5        # ... and so does this much time (bounds IMU intervals when hovering)
    max_keyframes: 25          # window cap: the oldest keyframe leaves beyond it
    min_keyframes: 10          # attempts start with this many keyframes (stage 2 needs >= 5)
  sfm:
    min_common_features: 30    # five-point pair and PnP need this many features
    min_pair_parallax_px: 40.0 # parallax of the five-point pair
    ransac_threshold_px: 2.0   # five-point RANSAC, point-to-epipolar-line distance
    ransac_confidence: 0.999
    min_triangulation_angle_deg: 1.0
    max_reprojection_error_px: 3.0  # PnP inlier threshold and post-BA outlier threshold
    min_pnp_inliers: 15
    bundle_adjustment_iterations: 10
    max_tracks_per_keyframe: 100    # longest tracks first, bounds the cost per attempt
  gyro:
    min_rotation_excitation: 0.05   # Yang & Shen: second-smallest singular value of the quaternion system
    robust_threshold_deg: 1.0       # pairs with a larger residual are down-weighted by 1/r
    camera_rotation_sigma_rad: 0.002  # SfM rotation noise per keyframe pair
    td_compensation_threshold_s: 0.001  # Huang VI-D: shift the stamps and re-align above this
    max_td_compensations: 10
    max_abs_td_s: 0.5
    max_gyro_bias_rad_s: 0.5
    huber_threshold: 3.0            # on the whitened rotation residual
    max_iterations: 30
    joint_refinement_iterations: 5  # joint visual-gyroscope bundle adjustment after stage 1 (0 = off)
    min_feature_sigma_px: 0.1       # floor of its feature noise (estimated robustly from the SfM residuals)
    joint_reprojection_loss_scale: 3.0  # Cauchy scale on its whitened reprojection residuals
  inertial:
    gravity_magnitude: 9.81
    max_gravity_magnitude_error: 1.0  # stage 2 |g| tolerance (m/s^2)
    huber_threshold: 2.5              # keyframe-triplet outlier weights
    reweighting_iterations: 3
    refinement_iterations: 3          # stage 3 re-linearizations of gravity
    max_translation_sigma_m: 0.02     # Yang & Shen: largest std of p_b_c before hand-off
    max_scale_relative_sigma: 0.02
    max_gravity_sigma_deg: 0.0        # largest std of the gravity tilt before hand-off (deg; 0 = no gate)
    max_accel_bias: 0.5
    camera_position_sigma_relative: 0.001  # SfM position noise relative to the window extent
    accel_bias_prior_sigma: 0.0       # m/s^2 per axis, zero-mean prior on ba in stage 3 (0 = none)
  convergence:
    stable_attempts: 2             # consecutive accepted attempts that must agree
    max_rotation_change_deg: 0.3
    max_translation_change_m: 0.02
    max_td_change_s: 0.001
    max_scale_change_relative: 0.02
    max_data_time_s: 0.0           # give up after this much data since the first or the last static frame (<= 0: never)
    skipped_keyframes_per_sigma_doubling: 1.0  # after a sigma gate fails by r x, no attempt for floor(this * log2(r)) keyframes (0: every keyframe)
  static_start:
    enabled: true
    window_s: 1.0                  # stillness judged over this much data
    max_gyro_std: 0.05             # rad/s per axis (loose enough for rotor vibration)
    max_accel_std: 0.8             # m/s^2 per axis
    max_parallax_px: 1.5           # image motion over the window (fitted motion field, noise removed)
    gyro_bias_prior_sigma: 0.005   # rad/s, prior on bg from the static mean
    gravity_prior_sigma_rad: 0.03  # prior on the gravity direction from the static mean
    prior_validity_s: 5.0          # priors apply if motion starts within this time

# Sliding-window backend (vio::BackendOptions). Absent keys keep these defaults; unknown keys are errors.
backend:
  marginalization:
    # Eigenvalues of the Jacobi-scaled (unit-diagonal) Hessians at or below this fraction of the
    # largest count as zero: dropped from the pseudo-inverse of the marginalized block and from the
    # prior's rows. Numerical zeros (e.g. the yaw/position gauge of VIO) are ~1e-16 of the
    # largest; genuine information lies well above the default.
    relative_eigenvalue_threshold: 1.0e-10
  estimator:
    # --- Window: window_size keyframes plus the newest frame ---
    window_size: 10                  # keyframes in the sliding window
    keyframe_parallax_px: 20.0       # second-newest is a keyframe at this mean feature motion vs the third-newest
    keyframe_min_common_features: 20 # ... or when it shares fewer features with it
    motion_only_non_keyframes: true  # after a non-keyframe, refine only the newest state (false: solve the window every frame)
    # --- Online calibration ---
    estimate_extrinsic: true         # false: T_b_c stays at the initializer's value
    estimate_td: true                # false: td stays at the initializer's value
    calibration_prior_from_initializer: true  # prior on T_b_c and td from the initializer's covariances
    reprojection_model: imu_interpolation  # imu_interpolation (Huang eq. 20) | feature_velocity (VINS-Mono)
    # --- Landmarks (inverse depth in the first observing state) ---
    min_observations: 3              # states that must see a triangulated landmark before it is used
    min_triangulation_angle_deg: 1.0 # largest ray angle needed to triangulate
    min_depth_m: 0.1                 # landmarks nearer / farther than these are dropped
    max_depth_m: 50.0
    max_landmarks: 200               # per solve, longest tracks first (<= 0: all)
    # --- Measurement model ---
    pixel_sigma: 1.0                 # feature position std (pixels)
    robust_loss: huber               # huber | cauchy
    loss_scale_px: 2.0               # reprojection residuals beyond this are down-weighted
    outlier_threshold_px: 3.0        # observations above this after a solve are removed
    # --- Solver (bounded: per frame) ---
    max_num_iterations: 8
    max_solver_time_s: 0.1           # wall-clock safety cap per solve (s; 0: none) for real-time use; iterations
                                     # bound a normal solve. A cap that binds (a loaded machine) makes results
                                     # depend on the load: 0 (configs/batch/uncapped_solver.yaml) gives
                                     # bit-identical runs whatever the load, with unbounded solve times
    function_tolerance: 0.001        # stop when an iteration lowers the cost by less than this fraction
    num_threads: 1                   # Ceres threads per solve; above 1 runs are not guaranteed bit-identical
    pose_covariance: false           # covariance of the newest pose after each solve (health, MAVLink ODOMETRY);
                                     # conditional on the window's oldest position and yaw; costs CPU per frame
    reintegrate_gyro_bias_change: 0.01   # rad/s: re-integrate preintegrations beyond this bias change
    reintegrate_accel_bias_change: 0.1   # m/s^2
    # --- Failure detection (then status failed; Reset() and re-initialize) ---
    min_tracked_landmarks: 15        # fewer used landmarks in the newest frame is a weak frame ...
    max_weak_frames: 3               # ... and more weak frames in a row than this fail
    max_gyro_bias: 1.0               # rad/s
    max_accel_bias: 2.5              # m/s^2
    max_position_jump_m: 1.0         # change of the previous newest state in one solve
    max_rotation_jump_deg: 30.0
    max_velocity_jump_m_s: 2.0
    # --- IMU gaps (lost readings) ---
    max_imu_gap_s: 0.05              # IMU sample intervals longer than this (s) are gaps
    max_bridged_imu_gap_s: 0.5       # gaps up to this (s) are bridged without a reset (the interpolated readings
                                     # across them integrated with the noise below, vision carrying the state);
                                     # longer ones fail (imu_gap) and re-initialize; = max_imu_gap_s: no bridging
    imu_gap_gyro_noise_density: 0.2  # rad/s/sqrt(Hz) assumed inside a gap (8 deg 1-sigma over 0.5 s)
    imu_gap_accel_noise_density: 1.0 # m/s^2/sqrt(Hz) assumed inside a gap (0.7 m/s 1-sigma over 0.5 s)

# Multi-camera MSCKF (vio::MsckfOptions; used when estimator: msckf): error-state EKF with clones at
# camera-0 times and online calibration of every camera (vio/msckf/msckf.h). Every key is optional.
msckf:
  # --- Window ---
  max_clones: 11                # clones kept; a track seen in this many is used at once
  # --- Calibration states estimated online (false: kept at the hand-off / sensor values) ---
  estimate_extrinsic: true      # T_b_c of every camera
  estimate_td: true             # td of every camera
  estimate_intrinsics: true     # fx fy cx cy and distortion of every camera (raw-pixel model)
  # --- Measurements ---
  pixel_sigma: 1.0              # feature position std (pixels)
  min_track_observations: 3     # a feature needs this many usable observations
  chi2_probability: 0.95        # chi-square (Mahalanobis) gate of each feature's projected residual
  max_features_per_update: 80   # longest tracks first (<= 0: all)
  # --- Triangulation (Gauss-Newton on the anchored inverse depth) ---
  triangulation_max_iterations: 10
  min_triangulation_angle_deg: 0.5   # largest angle between a feature's rays
  min_depth_m: 0.1              # nearer than this to any observing camera: rejected
  max_depth_m: 60.0             # farther than this from the anchor camera: rejected
  max_triangulation_error_px: 10.0   # largest reprojection error after triangulation
  # --- Consistency ---
  first_estimate_jacobians: true     # FEJ: keeps the 4 unobservable directions (position, yaw) unobservable
  # --- Initial std where the initializer's hand-off has no covariance (zero) ---
  initial_tilt_sigma_deg: 1.0
  initial_yaw_sigma_deg: 0.1    # unobservable: a small gauge prior
  initial_position_sigma_m: 0.01     # unobservable: a small gauge prior
  initial_velocity_sigma_m_s: 0.1
  initial_gyro_bias_sigma: 0.01      # rad/s
  initial_accel_bias_sigma: 0.1      # m/s^2
  extrinsic_rotation_sigma_deg: 1.0
  extrinsic_translation_sigma_m: 0.02
  td_sigma_s: 0.005
  focal_sigma_px: 5.0           # fx, fy (always from here: the hand-off has no intrinsics covariance)
  principal_point_sigma_px: 5.0 # cx, cy
  distortion_sigma: 0.01        # each distortion coefficient
  # --- Zero-velocity update at a standstill: v = 0 and the IMU samples read bias and gravity ---
  zupt_enabled: true            # standstill: median camera-0 feature motion below the disparity and
  zupt_max_disparity_px: 0.5    # the measurement passes its chi-square gate; then it updates the
  zupt_min_features: 10         # filter and the frame is not cloned (the moving clones stay)
  zupt_chi2_probability: 0.99   # gate of the whitened zero-velocity measurement
  zupt_velocity_sigma_m_s: 0.01 # std of "v_w_b = 0"
  zupt_imu_noise_scale: 1.0     # times the IMU's white noise in the measurement's IMU rows
  # --- Failure detection ---
  max_frames_without_update: 20 # camera-0 frames in a row with no feature passing the update
  max_gyro_bias: 1.0            # rad/s
  max_accel_bias: 2.5           # m/s^2
  max_imu_gap_s: 0.05           # longest IMU gap between two camera-0 frames

# Noise the initializer and the estimator assume (vio::ImuNoiseScale): the IMU's sensor.yaml densities
# times these factors. A datasheet describes the sensor at rest; on a multirotor, rotor vibration and
# errors the white-noise model lacks make the error over a preintegration interval larger (on the real
# EuRoC V1_01 IMU about 10x the accelerometer's and 8x the gyroscope's density over 0.1-1 s, see
# vio_sim --imu_residuals).
imu:
  gyro_noise_density_scale: 1.0
  gyro_random_walk_scale: 1.0
  accel_noise_density_scale: 1.0
  accel_random_walk_scale: 1.0
  # Measurement range (vio::ImuRange): a reading at or beyond it on any axis is saturated and refused
  # (counted like a non-finite one); 0 turns the check off. EuRoC's ADIS16448: +-1000 deg/s, +-18 g.
  gyro_range_rad_s: 17.45
  accel_range_m_s2: 176.5

# After an estimator failure (vio::RecoveryOptions): the pipeline re-initializes; with
# continue_world_frame the new estimate continues in the previous world frame. The last good state is
# carried forward with the IMU to the new initializer's keyframes; the new estimate is then moved by
# the yaw about gravity and the translation that put its oldest carried keyframe on the carried state
# (gravity fixes roll and pitch in both). Resets are still counted.
recovery:
  continue_world_frame: true
  max_carry_s: 10.0                  # carry the last good state at most this long (s); later: a new world frame

# Which estimate the frontend's gyro prior reads (vio::StagingOptions). 0: the newest (the frontend
# waits for the estimator). L = 1..16: the one L frames before it, so that the frontends of frames
# k+1 .. k+L run while the estimator takes frame k (vio_run --pipeline_threads 2, which sets 12 when
# this is 0; vio::RuntimeOptions::pipeline_threads 2 needs L >= 1); one thread with L gives the same
# outputs as two. L >= 1 takes one camera only.
staging:
  frontend_prediction_lag: 0
