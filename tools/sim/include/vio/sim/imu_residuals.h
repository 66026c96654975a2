#pragma once
// Statistics of an IMU's errors against a sequence's true motion: the residual of every sample is
// the measurement minus the trajectory's ideal reading (Trajectory::IdealImu) minus the true biases
// (the sequence's groundtruth rows). On a real-IMU hybrid (vio/sim/recorded_imu.h) that is the real
// sensor's error, vibration included (plus the little true motion the groundtruth spline misses);
// on a simulated sequence it is the simulated error model. Comparing the two says whether the
// simulator is as hard as the real sensor.

#include <array>
#include <vector>

#include <Eigen/Core>

#include "vio/sim/simulator.h"

namespace vio::sim {

struct ImuResidualOptions {
  /// Open-loop integration windows (s): the integrated residual is the velocity (accelerometer) or
  /// rotation (gyroscope) error an integration over this long accumulates, bias removed.
  std::vector<double> integration_windows_s = {0.1, 1.0};
  /// Spectrum: Welch's mean periodogram over segments of this many samples, summed per band.
  int segment_samples = 256;
  std::vector<double> band_edges_hz = {0.0, 5.0, 20.0, 50.0, 100.0};
  /// Bands from this edge up are the sensor's own on a real-IMU hybrid: a groundtruth spline's ideal
  /// IMU holds only below about a quarter of the groundtruth rate (20 Hz on EuRoC V1_01).
  double sensor_band_from_hz = 5.0;
};

/// One sensor (gyroscope in rad/s, accelerometer in m/s^2).
struct SensorResidualStats {
  Eigen::Vector3d std = Eigen::Vector3d::Zero();   ///< Per axis, about the mean.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  ///< Per axis (a bias error the truth misses).
  /// Per window of integration_windows_s: RMS over windows of the norm of the integrated residual
  /// less its mean (rad for the gyroscope, m/s for the accelerometer).
  std::vector<double> integrated_rms;
  /// Per band of band_edges_hz: the residual's variance in it per axis (units^2).
  std::vector<Eigen::Vector3d> band_variance;
  /// The white-noise density (units/sqrt(Hz)) whose integrated error over the longest window
  /// matches integrated_rms there: integrated_rms / sqrt(3 T).
  double equivalent_density = 0.0;
};

struct ImuResidualStats {
  int samples = 0;
  double rate_hz = 0.0;
  SensorResidualStats gyro, accel;
};

/// Per axis, the standard deviation of the residual's content in the bands from
/// options.sensor_band_from_hz up.
Eigen::Vector3d SensorBandStd(const SensorResidualStats& stats, const ImuResidualOptions& options);

/// An error when the sequence has fewer samples than one segment or its groundtruth rows are not at
/// the IMU samples (Scenario::groundtruth_rate kImu).
StatusOr<ImuResidualStats> MeasureImuResiduals(const SimulatedSequence& sequence, const ImuResidualOptions& options);

}  // namespace vio::sim
