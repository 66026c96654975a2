#pragma once
// Options of the whole pipeline (vio/backend/pipeline.h): the estimator choice and one aggregate
// per module. YAML mapping: vio/io/options_pipeline.h (top-level `estimator:`, sections
// `frontend:`, `initializer:`, `backend:`, `imu:`); commented defaults: configs/euroc_mono.yaml.

#include <string>

#include "vio/backend/options.h"
#include "vio/core/imu.h"
#include "vio/core/status.h"
#include "vio/frontend/options.h"
#include "vio/initializer/options.h"

namespace vio {

/// Scale factors from a sensor's datasheet densities (sensor.yaml) to the noise the initializer and
/// the estimator assume on its platform. A datasheet describes the sensor at rest; on a multirotor,
/// rotor vibration (about 0.5-1 m/s^2 per axis at 50-100 Hz on EuRoC) and errors the white-noise
/// model lacks make the error accumulated over a preintegration interval several times larger: on
/// the real EuRoC V1_01 IMU the open-loop error over 0.1-1 s is that of white noise at about 10x
/// the accelerometer's and 8x the gyroscope's datasheet density (vio_sim --imu_residuals).
struct ImuNoiseScale {
  double gyro_noise_density = 1.0;
  double gyro_random_walk = 1.0;
  double accel_noise_density = 1.0;
  double accel_random_walk = 1.0;

  /// `datasheet` with every density multiplied by its factor.
  ImuNoise Apply(const ImuNoise& datasheet) const;
  /// All factors finite and > 0.
  Status Validate() const;
};

/// Which vio::Estimator the pipeline runs after the initializer.
enum class EstimatorKind {
  kWindow,  ///< The Ceres sliding window (backend/window; options in PipelineOptions::backend); monocular.
  kMsckf,   ///< The multi-camera MSCKF (backend/msckf); not built yet: VioPipeline::Create rejects it.
};
/// "window" / "msckf".
std::string ToString(EstimatorKind kind);
StatusOr<EstimatorKind> EstimatorKindFromString(const std::string& name);

struct PipelineOptions {
  EstimatorKind estimator = EstimatorKind::kWindow;
  FrontendOptions frontend;
  InitializerOptions initializer;
  BackendOptions backend;  ///< The sliding window's options (read when estimator is kWindow).
  /// Applied to the sensor's noise densities (PipelineSensors::imu_noise) for the initializer and
  /// the estimator alike.
  ImuNoiseScale imu_noise_scale;

  /// Every section valid; the message names the section and the failing field.
  Status Validate() const;
};

}  // namespace vio
