#include "vio/core/imu.h"

#include <cmath>
#include <sstream>
#include <utility>

#include <glog/logging.h>

namespace vio {
namespace {

// A continuous white-noise density sigma_c sampled by averaging over dt has sigma_c / sqrt(dt);
// a random walk driven by sigma_c grows by sigma_c * sqrt(dt) over dt.
double WhiteNoiseSampleSigma(double density, double dt) {
  CHECK_GT(dt, 0.0) << "IMU sample interval must be positive";
  return density / std::sqrt(dt);
}

double RandomWalkStepSigma(double density, double dt) {
  CHECK_GT(dt, 0.0) << "IMU bias step interval must be positive";
  return density * std::sqrt(dt);
}

Status CheckDensity(const char* field, double value) {
  if (std::isfinite(value) && value > 0.0) return Status::Ok();
  std::ostringstream message;
  message << "ImuNoise." << field << " must be finite and > 0, got " << value;
  return Status::Error(message.str());
}

}  // namespace

double ImuNoise::GyroSampleSigma(double dt) const { return WhiteNoiseSampleSigma(gyro_noise_density, dt); }
double ImuNoise::AccelSampleSigma(double dt) const { return WhiteNoiseSampleSigma(accel_noise_density, dt); }
double ImuNoise::GyroBiasStepSigma(double dt) const { return RandomWalkStepSigma(gyro_random_walk, dt); }
double ImuNoise::AccelBiasStepSigma(double dt) const { return RandomWalkStepSigma(accel_random_walk, dt); }

Status ImuNoise::Validate() const {
  for (const auto& [field, value] : {std::pair<const char*, double>{"gyro_noise_density", gyro_noise_density},
                                     {"gyro_random_walk", gyro_random_walk},
                                     {"accel_noise_density", accel_noise_density},
                                     {"accel_random_walk", accel_random_walk}}) {
    if (Status status = CheckDensity(field, value); !status.ok()) return status;
  }
  return Status::Ok();
}

ImuSample InterpolateImu(const ImuSample& a, const ImuSample& b, double t) {
  CHECK_LT(a.t, b.t) << "InterpolateImu needs strictly increasing sample times";
  CHECK(t >= a.t && t <= b.t) << "InterpolateImu: t=" << t << " outside [" << a.t << ", " << b.t << "]";
  const double alpha = (t - a.t) / (b.t - a.t);
  ImuSample sample;
  sample.t = t;
  sample.gyro = (1.0 - alpha) * a.gyro + alpha * b.gyro;
  sample.accel = (1.0 - alpha) * a.accel + alpha * b.accel;
  return sample;
}

}  // namespace vio
