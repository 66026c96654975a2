# EuRoC-like sequence: EuRoC cam0 (752x480, pinhole-radtan, T_BS of V1_01's sensor.yaml) and the
# ADIS16448 IMU noise (imu0/sensor.yaml), motion from a real groundtruth file, Vicon-room-like scene.
#   vio_sim --scenario configs/sim/euroc_room.yaml --out /tmp/v101 --td_ms 20
#   vio_sim --scenario configs/sim/euroc_room.yaml --out /tmp/mh01 \
#           --trajectory ../shared/data/euroc_groundtruth/MH_01_easy.txt --start_s 20 --duration_s 60
# The scene adapts to any trajectory (room around a Vicon-room path, larger around a machine-hall path).
#
# Every key is optional unless marked "required"; the value after "default" is what an absent key
# means (defaults live in tools/sim/include/vio/sim/*.h). Unknown keys are errors. Relative paths
# in this file are resolved against the folder of this file, not the working directory (paths on
# the vio_sim command line are relative to the working directory).
# Time offset convention (td, the estimator's): an image stamped t_cam was exposed at IMU time
# t_cam + td.

seed: 1                      # default 1; drives noise, landmarks and texture (deterministic)
time_origin_ns: 1600000000000000000  # default 1600000000000000000; stamp of t = 0 (parametric motion)
camera_margin_s: 0.25        # default 0.25; no image within this of the trajectory ends (|td| <= it)
groundtruth_rate: imu        # default imu; imu (every IMU sample) or camera (cam0 exposures)

trajectory:
  type: groundtruth          # default huang_circle; huang_circle, rich_rotation or groundtruth
  groundtruth:
    # TUM ("t x y z qx qy qz qw", seconds) or EuRoC CSV (ns, p, q w-first): body poses in the world.
    # Fitted by a cumulative cubic B-spline on SO(3) x R3; IMU from its analytic derivatives.
    path: ../../../shared/data/euroc_groundtruth/V1_01_easy.txt  # required for groundtruth
    knot_spacing_s: 0.1      # default 0.1; control points average the poses within +-h/2 (smoothing)
    start_s: 0.0             # default 0; t = 0 is the first pose + max(start_s, knot_spacing_s)
    duration_s: 0.0          # default 0 = to the end of the file (minus 2 knots)
  # Parametric alternatives (used when type selects them): huang_circle takes the keys documented
  # with their defaults in configs/sim/huang_circle.yaml. rich_rotation: Lissajous position,
  # independent sinusoidal roll/pitch/yaw, p_i = center_i + A_i sin(2 pi t / P_i + phase_i).
  rich_rotation:
    center_w: [0.0, 0.0, 1.5]              # default [0, 0, 1.5] m
    amplitude_m: [1.5, 1.2, 0.4]           # default [1.5, 1.2, 0.4] m (x, y, z)
    period_s: [7.0, 5.0, 3.0]              # default [7, 5, 3]
    phase_rad: [0.0, 0.7, 1.9]             # default [0, 0.7, 1.9]
    angle_amplitude_rad: [0.35, 0.3, 0.8]  # default [0.35, 0.3, 0.8] (roll, pitch, yaw)
    angle_period_s: [2.3, 2.9, 6.1]        # default [2.3, 2.9, 6.1]
    angle_phase_rad: [0.3, 1.1, 0.0]       # default [0.3, 1.1, 0]
    duration_s: 30.0                       # default 30

imu:
  rate_hz: 200.0                         # default 200
  gyroscope_noise_density: 1.6968e-4     # default 1.6968e-4 rad/s/sqrt(Hz) (EuRoC ADIS16448)
  gyroscope_random_walk: 1.9393e-5       # default 1.9393e-5 rad/s^2/sqrt(Hz)
  accelerometer_noise_density: 2.0e-3    # default 2.0e-3 m/s^2/sqrt(Hz)
  accelerometer_random_walk: 3.0e-3      # default 3.0e-3 m/s^3/sqrt(Hz)
  add_noise: true                        # default true; white noise on every sample
  add_bias_random_walk: true             # default true; biases drift from the initial values
  initial_gyro_bias: [-0.0023, 0.0249, 0.0817]   # default [0, 0, 0] rad/s (close to V1_01's)
  initial_accel_bias: [-0.0236, 0.1210, 0.0748]  # default [0, 0, 0] m/s^2
  # Errors beyond the datasheet model (configs/sim/euroc_room_real_imu_model.yaml fits them to the
  # real V1_01 IMU). Drawn from their own random stream; not part of the truth's biases or noise.
  vibration: []              # default [] (none); list of narrow-band modes, each
                             #   {frequency_hz: (0, rate_hz/2), bandwidth_hz: > 0,
                             #    gyro_std: [0, 0, 0] rad/s, accel_std: [0, 0, 0] m/s^2} per axis
  bias_instability:          # first-order Gauss-Markov error per axis
    correlation_time_s: 1.0  # default 1.0 s
    gyro_std: [0, 0, 0]      # default [0, 0, 0] rad/s (off)
    accel_std: [0, 0, 0]     # default [0, 0, 0] m/s^2 (off)

cameras:                     # required: a list, one entry per camera
  - name: cam0               # default cam<i>
    model: pinhole-radtan    # default pinhole-radtan; or kannala-brandt
    resolution: [752, 480]   # default [752, 480] (width, height)
    # required; fx fy cx cy k1 k2 p1 p2 (EuRoC cam0)
    params: [458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
    # Camera in body: p_b = T_b_c p_c, row-major 4x4 (or EuRoC's {rows, cols, data}); default identity.
    T_b_c:
      rows: 4
      cols: 4
      data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
             0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
            -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
             0.0, 0.0, 0.0, 1.0]
    rate_hz: 20.0            # default 20
    td_s: 0.0                # default 0; true time offset (s); vio_sim --td_ms overrides camera 0's
    phase_s: 0.0             # default 0; camera-clock stamp of the first grid point, in [0, 1/rate)
  # A second camera (EuRoC cam1) would be another entry with its own params, T_b_c, td_s, phase_s.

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
