#pragma once
// Options of the whole pipeline (vio/backend/pipeline.h): the estimator choice and one aggregate
// per module. YAML mapping: vio/io/options_pipeline.h (top-level `estimator:`, sections
// `frontend:`, `initializer:`, `backend:`, `msckf:`, `imu:`, `recovery:`, `staging:`); commented
// defaults: configs/euroc_mono.yaml.

#include <string>

#include "vio/backend/options.h"
#include "vio/core/imu.h"
#include "vio/core/status.h"
#include "vio/frontend/options.h"
#include "vio/initializer/options.h"
#include "vio/msckf/options.h"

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
  kMsckf,   ///< The multi-camera MSCKF (backend/msckf; options in PipelineOptions::msckf).
};
/// "window" / "msckf".
std::string ToString(EstimatorKind kind);
StatusOr<EstimatorKind> EstimatorKindFromString(const std::string& name);

/// The IMU's measurement range: a reading at or beyond it on any axis is saturated (clipped by
/// the sensor), so it is refused like a non-finite one. Defaults: EuRoC's ADIS16448 (+-1000 deg/s,
/// +-18 g); 0 turns the check off.
struct ImuRange {
  double gyro_rad_s = 17.45;
  double accel_m_s2 = 176.5;

  /// `sample` below the range on every axis (or the check off), else an error naming the axis.
  Status Check(const ImuSample& sample) const;
  /// Both finite and >= 0.
  Status Validate() const;
};

/// What the pipeline does after an estimator failure, besides re-initializing.
struct RecoveryOptions {
  /// The new estimate continues in the previous world frame: the last good state is carried
  /// forward with the IMU (dead reckoning) to the new initializer's keyframes, and the new
  /// estimate is moved by the yaw rotation about gravity and the translation that put its oldest
  /// carried keyframe on the carried state (roll and pitch are both gravity's). false: each
  /// re-initialization starts a new world frame.
  bool continue_world_frame = true;
  /// The last good state is carried at most this long (s of IMU time): the new estimate is
  /// aligned through a keyframe at most this long after the last good state, else it starts a new
  /// world frame (dead reckoning drifts with up to the cube of time).
  double max_carry_s = 10.0;

  /// max_carry_s finite and > 0.
  Status Validate() const;
};

/// The deepest StagingOptions::frontend_prediction_lag: the bias, extrinsic and td change little over
/// 16 frames (0.8 s at 20 Hz); beyond that the prior would age, and the stage holds every frame
/// (image included) that runs ahead of the estimator.
constexpr int kMaxFrontendPredictionLag = 16;

/// How the frontend step of a frame depends on the estimator's steps (vio/backend/frontend_stage.h).
struct StagingOptions {
  /// Which estimate the frontend's gyro prior of a frame reads (bias, extrinsic, td): 0, the
  /// newest, left by the frame before it, so that the frontend waits for the estimator; L >= 1, the
  /// one left L frames before that, so that the frontend steps of frames k+1 .. k+L can run while
  /// the estimator takes frame k (vio::Runtime with RuntimeOptions::pipeline_threads 2 needs L >= 1;
  /// a deeper lag lets the frontend thread keep working through a long estimator step, such as an
  /// initialization attempt). With L >= 1 a frame is also processed only once the IMU reaches its
  /// exposure under that estimate's td, and every accepted frame goes through its tracker (one
  /// dropped by the queue bound too), so that one thread and two give the same outputs. L >= 1 takes
  /// one camera only.
  int frontend_prediction_lag = 0;

  /// frontend_prediction_lag 0 to kMaxFrontendPredictionLag.
  Status Validate() const;
};

struct PipelineOptions {
  EstimatorKind estimator = EstimatorKind::kWindow;
  FrontendOptions frontend;
  InitializerOptions initializer;
  BackendOptions backend;  ///< The sliding window's options (read when estimator is kWindow).
  MsckfOptions msckf;      ///< The MSCKF's options (read when estimator is kMsckf).
  /// Applied to the sensor's noise densities (PipelineSensors::imu_noise) for the initializer and
  /// the estimator alike.
  ImuNoiseScale imu_noise_scale;
  /// Saturated IMU readings are refused (section imu: as well).
  ImuRange imu_range;
  RecoveryOptions recovery;
  StagingOptions staging;

  /// Every section valid; the message names the section and the failing field.
  Status Validate() const;
};

}  // namespace vio
