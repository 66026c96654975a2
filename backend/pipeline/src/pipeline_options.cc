#include "vio/backend/pipeline_options.h"

#include <cmath>
#include <string>
#include <utility>

namespace vio {

std::string ToString(EstimatorKind kind) {
  switch (kind) {
    case EstimatorKind::kWindow: return "window";
    case EstimatorKind::kMsckf: return "msckf";
  }
  return "unknown";
}

StatusOr<EstimatorKind> EstimatorKindFromString(const std::string& name) {
  if (name == "window") return EstimatorKind::kWindow;
  if (name == "msckf") return EstimatorKind::kMsckf;
  return Status::Error("unknown estimator '" + name + "' (window | msckf)");
}

ImuNoise ImuNoiseScale::Apply(const ImuNoise& datasheet) const {
  ImuNoise n = datasheet;
  n.gyro_noise_density *= gyro_noise_density;
  n.gyro_random_walk *= gyro_random_walk;
  n.accel_noise_density *= accel_noise_density;
  n.accel_random_walk *= accel_random_walk;
  return n;
}

Status ImuNoiseScale::Validate() const {
  for (const auto& [field, value] : {std::pair<const char*, double>{"gyro_noise_density_scale", gyro_noise_density},
                                     {"gyro_random_walk_scale", gyro_random_walk},
                                     {"accel_noise_density_scale", accel_noise_density},
                                     {"accel_random_walk_scale", accel_random_walk}}) {
    if (!(std::isfinite(value) && value > 0.0)) return Status::Error(std::string(field) + ": must be finite and > 0");
  }
  return Status::Ok();
}

Status ImuRange::Check(const ImuSample& sample) const {
  for (int axis = 0; axis < 3; ++axis) {
    if (gyro_rad_s > 0.0 && std::abs(sample.gyro[axis]) >= gyro_rad_s) {
      return Status::Error("IMU sample at t = " + std::to_string(sample.t) + " s: saturated gyro (axis " +
                           std::to_string(axis) + ": " + std::to_string(sample.gyro[axis]) + " rad/s, range " +
                           std::to_string(gyro_rad_s) + ")");
    }
    if (accel_m_s2 > 0.0 && std::abs(sample.accel[axis]) >= accel_m_s2) {
      return Status::Error("IMU sample at t = " + std::to_string(sample.t) + " s: saturated accel (axis " +
                           std::to_string(axis) + ": " + std::to_string(sample.accel[axis]) + " m/s^2, range " +
                           std::to_string(accel_m_s2) + ")");
    }
  }
  return Status::Ok();
}

Status ImuRange::Validate() const {
  if (!(std::isfinite(gyro_rad_s) && gyro_rad_s >= 0.0))
    return Status::Error("gyro_range_rad_s: must be finite and >= 0");
  if (!(std::isfinite(accel_m_s2) && accel_m_s2 >= 0.0))
    return Status::Error("accel_range_m_s2: must be finite and >= 0");
  return Status::Ok();
}

Status RecoveryOptions::Validate() const {
  if (!(std::isfinite(max_carry_s) && max_carry_s > 0.0)) return Status::Error("max_carry_s: must be finite and > 0");
  return Status::Ok();
}

Status StagingOptions::Validate() const {
  if (frontend_prediction_lag < 0 || frontend_prediction_lag > kMaxFrontendPredictionLag) {
    return Status::Error("frontend_prediction_lag: must be 0 to " + std::to_string(kMaxFrontendPredictionLag));
  }
  return Status::Ok();
}

Status PipelineOptions::Validate() const {
  if (Status s = frontend.Validate(); !s.ok()) return Status::Error("frontend: " + s.message());
  if (Status s = initializer.Validate(); !s.ok()) return Status::Error("initializer: " + s.message());
  if (Status s = backend.Validate(); !s.ok()) return Status::Error("backend: " + s.message());
  if (Status s = msckf.Validate(); !s.ok()) return s;  // its messages start with "msckf."
  if (Status s = imu_noise_scale.Validate(); !s.ok()) return Status::Error("imu: " + s.message());
  if (Status s = imu_range.Validate(); !s.ok()) return Status::Error("imu: " + s.message());
  if (Status s = recovery.Validate(); !s.ok()) return Status::Error("recovery: " + s.message());
  if (Status s = staging.Validate(); !s.ok()) return Status::Error("staging: " + s.message());
  return Status::Ok();
}

}  // namespace vio
