# EuRoC-like sequence whose simulated IMU is as rough as the real EuRoC MAV's: as
# configs/sim/euroc_room_realistic.yaml (EuRoC cam0, a Vicon-like room, realistic images), with an
# IMU error model fitted to the real V1_01 IMU's residuals (real IMU minus the groundtruth spline's
# ideal IMU, vio_sim --imu_residuals on the --imu_from --fuse_imu=false hybrid): rotor vibration as narrow-band noise
# per axis and a bias instability, on top of the ADIS16448 datasheet white noise and random walk.
#   vio_sim --scenario configs/sim/euroc_room_real_imu_model.yaml --out /tmp/v101_imu_model
# Fitted (tools/sim/fit_imu_error_model.py) on statistics the 20 Hz groundtruth's spline cannot
# distort: per axis std and band powers from 5 Hz up, and the open-loop integration error over 0.1
# and 1 s; test/sim/sim_imu_error_model_test.cc checks them against the real IMU within 30 %.
# The estimator is not told about these errors: truth.yaml keeps the datasheet densities.
# Keys left out take the defaults that configs/sim/euroc_room.yaml documents.

trajectory:
  type: groundtruth
  groundtruth:
    path: ../../../shared/data/euroc_groundtruth/V1_01_easy.txt
    knot_spacing_s: 0.1      # --imu_from replaces it by the IMU's interval (fused motion; vio/sim/recorded_imu.h)

imu:
  initial_gyro_bias: [-0.0023, 0.0249, 0.0817]   # close to V1_01's
  initial_accel_bias: [-0.0236, 0.1210, 0.0748]
  # Narrow-band noise per axis (rad/s, m/s^2): white noise through a band-pass resonator, zeros at DC and Nyquist.
  vibration:   # FIT BEGIN
    - {frequency_hz: 9, bandwidth_hz: 6, gyro_std: [0.01181, 0.0268, 0.02648], accel_std: [0.2639, 0.08031, 0.1118]}
    - {frequency_hz: 35, bandwidth_hz: 30, gyro_std: [0.01771, 0.0001039, 0.00136], accel_std: [0.1548, 0.3143, 0.05934]}
    - {frequency_hz: 92, bandwidth_hz: 20, gyro_std: [0.004531, 0.04004, 0.01906], accel_std: [1.029, 0.3801, 0.8148]}
  bias_instability:   # first-order Gauss-Markov, not part of the true biases
    correlation_time_s: 1
    gyro_std: [0.001283, 0.001283, 0.001283]
    accel_std: [0.02492, 0.02492, 0.02492]   # FIT END

cameras:
  - name: cam0
    model: pinhole-radtan
    resolution: [752, 480]
    params: [458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
    T_b_c:
      rows: 4
      cols: 4
      data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
             0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
            -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
             0.0, 0.0, 0.0, 1.0]
    rate_hz: 20.0

scene:
  kind: room

render:
  pixel_noise_sigma: 2.0     # grey levels, about a real 8-bit sensor's read and shot noise
  blur_sigma_px: 0.8         # optics and a little motion blur
  exposure_amplitude: 0.3    # gain 1 +- 0.3: auto-exposure swings
  exposure_period_s: 8.0
