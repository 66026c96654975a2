# EuRoC-like sequence with realistic images, for real-IMU hybrids and benchmarks: as
# configs/sim/euroc_room.yaml (EuRoC cam0, ADIS16448 noise, a Vicon-like room, motion from a
# groundtruth file), with sensor noise, optical blur and a slow auto-exposure change in the images.
#   vio_sim --scenario configs/sim/euroc_room_realistic.yaml --out /tmp/v101_real_imu \
#           --trajectory ../shared/data/euroc_micro/mav0/state_groundtruth_estimate0/data.csv \
#           --imu_from ../shared/data/euroc_micro/mav0/imu0/data.csv
# With --imu_from the imu: section gives only the noise densities written to truth.yaml (the samples
# and biases come from the real IMU and the groundtruth). Keys left out take the defaults that
# configs/sim/euroc_room.yaml documents. Relative paths are resolved against this file's folder.

trajectory:
  type: groundtruth
  groundtruth:
    path: ../../../shared/data/euroc_groundtruth/V1_01_easy.txt
    knot_spacing_s: 0.1      # --imu_from replaces it by the IMU's interval (fused motion; vio/sim/recorded_imu.h)

imu:
  initial_gyro_bias: [-0.0023, 0.0249, 0.0817]   # close to V1_01's
  initial_accel_bias: [-0.0236, 0.1210, 0.0748]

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
