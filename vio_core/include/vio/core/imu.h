#pragma once
// IMU measurements and noise model. Body (IMU) frame `b`; gravity in world is [0, 0, -9.81].

#include <vector>

#include <Eigen/Core>

#include "vio/core/status.h"

namespace vio {

constexpr double kGravityMagnitude = 9.81;

/// World gravity vector (world z up).
inline Eigen::Vector3d GravityWorld() { return Eigen::Vector3d(0.0, 0.0, -kGravityMagnitude); }

/// One IMU sample: angular rate of b in b (rad/s) and specific force in b (m/s^2), at IMU time `t` (s).
struct ImuSample {
  double t = 0.0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
};

/// Continuous-time noise densities, as in EuRoC's imu0/sensor.yaml (defaults: ADIS16448 there).
struct ImuNoise {
  double gyro_noise_density = 1.6968e-4;  ///< rad / s / sqrt(Hz)
  double gyro_random_walk = 1.9393e-5;    ///< rad / s^2 / sqrt(Hz)
  double accel_noise_density = 2.0e-3;    ///< m / s^2 / sqrt(Hz)
  double accel_random_walk = 3.0e-3;      ///< m / s^3 / sqrt(Hz)

  /// Discrete white-noise standard deviation of one sample taken over `dt` seconds.
  double GyroSampleSigma(double dt) const;
  double AccelSampleSigma(double dt) const;
  /// Standard deviation of the bias change over `dt` seconds.
  double GyroBiasStepSigma(double dt) const;
  double AccelBiasStepSigma(double dt) const;

  /// All densities finite and > 0.
  Status Validate() const;
};

/// Linearly interpolated sample at time t; requires a.t <= t <= b.t and a.t < b.t.
ImuSample InterpolateImu(const ImuSample& a, const ImuSample& b, double t);

}  // namespace vio
