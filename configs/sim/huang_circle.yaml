# Simulation setup of Huang, Liu & Wan, "Online Initialization and Extrinsic Spatial-Temporal
# Calibration for Monocular Visual-Inertial Odometry", Sec. VII-B (footnotes 1-3).
#   vio_sim --scenario configs/sim/huang_circle.yaml --out /tmp/huang --td_ms 50
#
# Every key is optional unless marked "required"; the value after "default" is what an absent key
# means (defaults live in tools/sim/include/vio/sim/*.h). Unknown keys are errors. Relative paths
# are resolved against the folder of this file, not the working directory.
# Time offset convention (td, the estimator's): an image stamped t_cam was exposed at IMU time
# t_cam + td. Huang et al.'s t_d is -td.

seed: 1                      # default 1; drives noise, landmarks and texture (deterministic)
time_origin_ns: 1600000000000000000  # default 1600000000000000000; stamp of t = 0 (parametric motion)
camera_margin_s: 0.25        # default 0.25; no image within this of the trajectory ends (|td| <= it)
groundtruth_rate: imu        # default imu; imu (every IMU sample) or camera (cam0 exposures)

trajectory:
  type: huang_circle         # default huang_circle; huang_circle, rich_rotation or groundtruth
  huang_circle:
    # p = center_w + [r cos th, r sin th, A sin(k th)], th = 2 pi laps t / duration;
    # yaw follows the tangent, roll and pitch oscillate. A * k = 4 m gives 25.527 m per lap (paper).
    radius_m: 3.0            # default 3.0
    center_w: [0.0, 0.0, 1.5]  # default [0, 0, 1.5] m
    vertical_amplitude_m: 1.0  # default 1.0 (A)
    vertical_cycles: 4.0     # default 4.0 (k, oscillations per lap)
    laps: 1.0                # default 1.0
    duration_s: 20.0         # default 20.0 (time for all laps)
    roll_amplitude_rad: 0.15   # default 0.15
    roll_period_s: 3.1       # default 3.1
    pitch_amplitude_rad: 0.12  # default 0.12
    pitch_period_s: 4.3      # default 4.3
  # rich_rotation (Lissajous position, sinusoidal roll/pitch/yaw) and groundtruth (spline fitted to a
  # TUM or EuRoC file: path, knot_spacing_s, start_s, duration_s) take the keys documented with their
  # defaults in configs/sim/euroc_room.yaml.

imu:
  rate_hz: 200.0                         # default 200
  gyroscope_noise_density: 0.00017       # default 1.6968e-4 rad/s/sqrt(Hz) (EuRoC ADIS16448)
  gyroscope_random_walk: 0.00002         # default 1.9393e-5 rad/s^2/sqrt(Hz)
  accelerometer_noise_density: 0.002     # default 2.0e-3 m/s^2/sqrt(Hz)
  accelerometer_random_walk: 0.003       # default 3.0e-3 m/s^3/sqrt(Hz)
  add_noise: true                        # default true; white noise on every sample
  add_bias_random_walk: true             # default true; biases drift from the initial values
  initial_gyro_bias: [-0.0023, 0.0249, 0.0817]   # default [0, 0, 0] rad/s
  initial_accel_bias: [-0.0236, 0.1210, 0.0748]  # default [0, 0, 0] m/s^2

cameras:                     # required: a list, one entry per camera
  - name: cam0               # default cam<i>
    model: pinhole-radtan    # default pinhole-radtan; or kannala-brandt
    resolution: [640, 640]   # default [752, 480] (width, height)
    params: [460.0, 460.0, 255.0, 255.0, 0.0, 0.0, 0.0, 0.0]  # required; fx fy cx cy k1 k2 p1 p2
    # Camera in body: p_b = T_b_c p_c, row-major 4x4 (or EuRoC's {rows, cols, data}); default identity.
    # Here R_b_c = 180 deg about x, p_b_c = [0.1, 0.04, 0.03] m: the camera looks down at the floor.
    T_b_c: [1.0,  0.0,  0.0, 0.10,
            0.0, -1.0,  0.0, 0.04,
            0.0,  0.0, -1.0, 0.03,
            0.0,  0.0,  0.0, 1.0]
    rate_hz: 20.0            # default 20
    td_s: 0.0                # default 0; true time offset (s); vio_sim --td_ms overrides camera 0's
    phase_s: 0.0             # default 0; camera-clock stamp of the first grid point, in [0, 1/rate)

scene:
  kind: room                 # default room (8 x 8 x 4 m minimum, 2 m margin) or hall (30 x 30 x 10, 8 m)
  min_size_m: [0.0, 0.0, 0.0]  # default [0, 0, 0] = the kind's minimum size
  margin_m: -1.0             # default -1 = the kind's margin around the trajectory's bounding box
  floor_clearance_m: 1.5     # default 1.5; floor this far below the lowest body position
  texture:
    base_cell_m: 0.0         # default 0 = 1/16 of the shortest horizontal side (0.5 m in an 8 m room)
    levels: 3                # default 3 superposed cell grids (each cell corner is a corner feature)
    level_ratio: 3.0         # default 3; cell size ratio between levels
    level_gain: 0.55         # default 0.55; contrast of each finer level relative to the previous
    min_grey: 20.0           # default 20
    max_grey: 235.0          # default 235

render:                      # image effects, all off by default
  pixel_noise_sigma: 0.0     # default 0; Gaussian noise, grey levels
  blur_sigma_px: 0.0         # default 0; Gaussian blur, pixels
  exposure_amplitude: 0.0    # default 0; gain 1 + a sin(2 pi t / period), a in [0, 1)
  exposure_period_s: 8.0     # default 8

features:                    # feature-level observations (features.csv and the in-memory API)
  landmarks_per_m2: 50.0     # default 50; landmarks on the walls
  max_per_frame: 500         # default 500 (the paper's cap); fixed random priority keeps tracks long
  pixel_noise_sigma: 1.0     # default 1.0 px
  border_px: 2.0             # default 2.0
  min_depth_m: 0.1           # default 0.1
