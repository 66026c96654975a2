# configs/euroc_mono.yaml for a real multirotor IMU (EuRoC's MAV): every key not written here keeps
# the default of configs/euroc_mono.yaml (absent keys are the code defaults).
#   vio_run --dataset V1_01_easy --out /tmp/run --config configs/euroc_mono_real_imu.yaml
#
# The datasheet densities in a sensor.yaml describe the IMU at rest. On EuRoC's MAV, rotor vibration
# (0.5-1.1 m/s^2 per accelerometer axis, mostly at 50-100 Hz) and errors the white-noise model lacks
# make the open-loop error over 0.1-1 s that of white noise at 9-11x the accelerometer's and 8-10x
# the gyroscope's datasheet density (real V1_01 IMU against its groundtruth, vio_sim --imu_residuals).
# Weighted at the datasheet values, the IMU factors overrule the camera and bias the extrinsic
# rotation (0.45 deg on the real-IMU V1_02 hybrid, 0.16 deg with these factors; ATE 0.077 -> 0.047 m,
# tools/real_imu/real_imu_table.sh). On the simulated IMU (datasheet white noise) they cost accuracy
# instead (V1_02 twin ATE 0.006 -> 0.016 m), hence not the default.
#
# Keyframes 35 px apart and attempts from 8 of them (default 50 px, 10) bring the initialization from
# 3.9 to 2.9 s after the motion starts on the real-IMU V1_02 hybrid (simulated-IMU twin: 3.4 -> 2.4 s,
# ATE 0.0071 -> 0.0062 m, so these two could become the defaults once the whole test suite agrees).
#
# The lever arm p_b_c is weakly observable from a few seconds of gentle flight: its sigma on the
# real-IMU V1_01 hybrid stays at 2.3-3.7 cm, above the default 2 cm gate, for 13-18 s after the motion
# starts (initialized after 22.7-23.7 s of data). The estimator refines p_b_c online from the
# initializer's covariance, so the gate is 5 cm here (V1_01: initialized after 9.1-13.2 s).
# Not set here: initializer.inertial.accel_bias_prior_sigma. A zero-mean 0.1 m/s^2 prior on the
# accelerometer bias lowers the initializer's median gravity error on the real-IMU V1_02 hybrid
# (1.07 -> 0.76 deg) but raises it on V1_01 (0.50 -> 0.68 deg, success 78 -> 68 %) and on the
# simulated V1_02 twin (0.20 -> 0.80 deg, true |ba| 0.14 m/s^2): it trades gravity for bias error.
#
# Gravity: with only 1.5-2.5 s of motion, stage 3 can pass the translation and scale gates with the
# gravity tilt still 2 deg off (real-IMU V1_02 hybrid, starts at 15.2 and 23.2 s: 2.0-2.2 deg, the
# accelerometer bias taking the rest). Waiting until the tilt's sigma is below 0.5 deg brings the
# V1_02 init bench from 71 to 100 % success (gravity median 1.44 -> 0.69 deg, 0.5 s more data) and
# leaves V1_01's at 79 % (gravity 0.52 -> 0.50 deg); vio_init_bench writes the sigma per run.
#
# Window: 15 keyframes instead of 10. The real IMU's errors are better averaged over a longer
# window: on the real-IMU hybrids (tools/real_imu/real_imu_table.sh, shifts 0 and +-100 ms, means,
# 2026-12-24; the default motion-only frames throughout) ATE V1_02 / V1_01 with 10 keyframes
# 0.0447 / 0.0691 m, 12: 0.0426 / 0.0657, 15: 0.0331 / 0.0618, 18: 0.0290 / 0.0557, 20: 0.0244 /
# 0.0545 m. Each keyframe more makes the whole-window solves longer: processor time per V1_02 frame
# 11-16 ms with 12, 16-18 ms with 18, 22-25 ms with 20 (p99 25-44, 43-48, 59-72 ms), so 15 is the
# trade here; raise it where the processor has the room. On the simulated default sequence 15
# keyframes give ATE -17 % over 12 seeds and a tracking-frame p99 30 % higher than 10.
#
# Bias random walks 75x (gyroscope) and 10x (accelerometer) the datasheet's: the real V1_01 IMU's
# biases wander as a first-order Gauss-Markov process (correlation time 1 s, 1.3e-3 rad/s and 0.025
# m/s^2; configs/sim/euroc_room_real_imu_model.yaml's fit), whose change over 0.3-1 s (IMU factors
# join keyframes a few frames apart) is that of a random walk 74-87x and 9-11x the datasheet's.
# Window estimator, shifts 0 and +-100 ms, means (2026-12-24): V1_01 ATE 0.0618 -> 0.0521 m, V1_02
# 0.0331 -> 0.0308 m, a rendered V1_02 with that fitted error model (vio_sim --scenario
# configs/sim/euroc_room_real_imu_model.yaml) 0.0275 -> 0.0245 m; init bench unchanged (V1_01 79 ->
# 81 %, V1_02 100 %). Other pairs tried (gyro/accel): 5/5 0.0524 / 0.0305, 30/10 0.0516 / 0.0333,
# 30/5 0.0519 / 0.0324, 30/3 0.0528 / 0.0333, 10/5 0.0487 / 0.0321 m (V1_01 / V1_02).
# The MSCKF (--backend msckf) answers unevenly: V1_01 0.0870 -> 0.0803 m and the rendered model
# 0.0374 -> 0.0256 m (shift 0), but V1_02 0.030 -> 0.045 m at every shift; with it on such data, 1
# and 1 are the safer choice.
backend:
  estimator:
    window_size: 15

initializer:
  keyframes:
    min_parallax_px: 35.0
    min_keyframes: 8
  inertial:
    max_translation_sigma_m: 0.05
    max_gravity_sigma_deg: 0.5

imu:
  gyro_noise_density_scale: 8.0
  gyro_random_walk_scale: 75.0
  accel_noise_density_scale: 10.0
  accel_random_walk_scale: 10.0
