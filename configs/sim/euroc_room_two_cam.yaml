# Two asynchronous cameras with EuRoC's cam0 + cam1 geometry (MIMC-VINS's rig, issue 13): as
# configs/sim/euroc_room_realistic.yaml (ADIS16448 noise, a Vicon-like room, motion from a
# groundtruth file, image noise, blur and auto-exposure), with cam1 (EuRoC cam1's intrinsics and
# T_BS) exposed half a period (25 ms) after cam0 and with its own time offset, +5 ms from cam0's.
#   vio_sim --scenario configs/sim/euroc_room_two_cam.yaml --out /tmp/v101_two_cam [--td_ms X]
# writes mav0/cam0 and mav0/cam1 (each with its own data.csv stamps and sensor.yaml) and truth.yaml
# with both cameras' true T_b_c and td; --td_ms moves cam0's td only (cam1 keeps td_s below).
# Keys left out take the defaults that configs/sim/euroc_room.yaml documents. Relative paths are
# resolved against this file's folder.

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
    td_s: 0.0
    phase_s: 0.0
  - name: cam1
    model: pinhole-radtan
    resolution: [752, 480]
    params: [457.587, 456.134, 379.999, 255.238, -0.28368365, 0.07451284, -0.00010473, -3.55590700e-05]
    T_b_c:
      rows: 4
      cols: 4
      data: [0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556,
             0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024,
            -0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038,
             0.0, 0.0, 0.0, 1.0]
    rate_hz: 20.0
    td_s: 0.005              # cam1's own time offset: +5 ms from cam0's (0)
    phase_s: 0.025           # exposed 25 ms after cam0 (half the 50 ms period)

scene:
  kind: room

render:
  pixel_noise_sigma: 2.0     # grey levels, about a real 8-bit sensor's read and shot noise
  blur_sigma_px: 0.8         # optics and a little motion blur
  exposure_amplitude: 0.3    # gain 1 +- 0.3: auto-exposure swings
  exposure_period_s: 8.0
