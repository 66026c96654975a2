#pragma once
// The motion a real IMU measured, pinned to the groundtruth poses it was recorded along.
//
// A groundtruth file samples the motion at 20-40 Hz, and a spline through its poses is smoother
// than the motion the IMU felt between them. Images rendered along that spline and paired with the
// real IMU then disagree with it in a way no real rig does: where the rendered camera moves less
// than the accelerometer says, both this project's estimator and OpenVINS shrink the trajectory
// (V1_01's 20 Hz groundtruth: 2.0-2.7 % too small; a simulated twin with images from 0.1 s knots
// and its IMU from 0.05 s knots: 2.5 % too small, the reverse pairing 2.5 % too large).
//
// FuseGroundtruthWithImu returns poses at every IMU sample within the groundtruth's span:
//   rotation: the bias-corrected gyro integrated from each groundtruth pose towards the next, its
//             mismatch there spread linearly over the interval (hits every groundtruth rotation);
//   position: least squares of the second differences against the world acceleration
//             R_w_b (accel - ba) + g (sigma accel_sigma) and of the positions interpolated at the
//             groundtruth stamps against them (sigma position_sigma_m).
// Low-frequency accelerometer errors cannot leak into the motion: the groundtruth positions pin it
// every 25-50 ms, where a bias of 0.05 m/s^2 moves a point by 0.02 mm. The rotor vibration does
// enter, as micrometres of motion.

#include "vio/core/status.h"
#include "vio/io/trajectory.h"
#include "vio/sim/simulator.h"

namespace vio::sim {

struct GroundtruthFusionOptions {
  /// Groundtruth position accuracy (m): the fit stays within a small fraction of it.
  double position_sigma_m = 1e-3;
  /// Accelerometer noise per sample (m/s^2), about the standard deviation of EuRoC's vibration.
  double accel_sigma = 0.5;

  Status Validate() const;
};

/// `groundtruth`: poses on their own clock, whose stamp s was taken at IMU time s - delay_s
/// (EstimateGroundtruthDelay). The result is on the groundtruth's clock too (IMU stamp + delay_s), so
/// it replaces the groundtruth poses wherever they are used. An error when fewer than three IMU
/// samples lie within the groundtruth's span or the least-squares system is singular.
StatusOr<io::Trajectory> FuseGroundtruthWithImu(const io::Trajectory& groundtruth, const RecordedImu& imu,
                                                double delay_s, const GroundtruthFusionOptions& options);

}  // namespace vio::sim
