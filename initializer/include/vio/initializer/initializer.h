#pragma once
// Staged bootstrap of a monocular VIO with online spatial-temporal calibration.
//
// Feed tracked frames (camera clock, undistorted normalized feature coordinates, e.g.
// FeatureTracker output or simulated observations), each with the IMU (IMU clock) received so far;
// each call updates result(). The initializer holds no IMU: the caller owns one ImuBuffer
// (vio/core/imu_buffer.h; in the pipeline, VioPipeline's) and keeps in it the samples from
// ImuNeededFrom(oldest frame of the window, td guess, GyroAlignmentOptions::max_abs_td_s) on. The
// initializer is synchronous and single-threaded; it never blocks.
//
//   static start  -> while IMU variance and image motion (MeasureImageMotion: the fitted motion
//                    field, feature noise removed) are both low over a window: status
//                    kStaticWaitingForMotion; the gyro bias and gravity direction are averaged and
//                    become priors once motion starts.
//   keyframes     -> a frame enters the window when it has enough parallax (or too few tracks,
//                    or too long a gap); otherwise it is dropped. Beyond max_keyframes the oldest
//                    keyframe leaves the window (two-way selection: newest or oldest).
//   attempt       -> on every new keyframe once min_keyframes are in the window:
//                    stage 0 SfM, stage 1 rotation/td/bg, the joint visual-gyroscope bundle
//                    adjustment (RefineWithVisualGyroscope) and stage 1 again on its poses,
//                    stage 2 scale/gravity/translation, stage 3 refinement with |g|, then
//                    uncertainty and stability checks.
//
// The result is final once status is kSucceeded or kFailed; Reset() starts over.

#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/calibration.h"
#include "vio/core/imu.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/init_estimate.h"
#include "vio/core/se3.h"
#include "vio/core/status.h"
#include "vio/core/tracked_frame.h"
#include "vio/initializer/options.h"
#include "vio/initializer/types.h"

namespace vio {

/// What the initializer knows about the sensors. It is monocular and reads camera 0 only: its mean
/// focal length converts the pixel thresholds of the options; its T_b_c is used by
/// ExtrinsicMode::kKnown (fixed) and kInitialGuess (starting point), its td by
/// TimeOffsetMode::kFixed, or as the starting guess when estimated.
struct InitializerSensors {
  /// Exactly one camera: Validate() rejects an empty list and more than one camera.
  std::vector<CameraCalibration> cameras;
  ImuNoise imu_noise;

  Status Validate() const;
};

enum class InitStatus { kWaitingForData, kStaticWaitingForMotion, kSucceeded, kFailed };
/// "waiting_for_data" / "static_waiting_for_motion" / "succeeded" / "failed".
std::string ToString(InitStatus status);

/// Averages over a static period (IMU clock).
struct StaticPrior {
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();        ///< Mean gyro (rad/s, in b).
  Eigen::Vector3d bg_sigma = Eigen::Vector3d::Zero();  ///< Std of that mean (rad/s).
  /// Unit gravity direction in b (opposite the mean specific force; ignores the accelerometer bias).
  Eigen::Vector3d gravity_direction_b = Eigen::Vector3d(0.0, 0.0, -1.0);
  double t_end = 0.0;       ///< IMU time of the last static sample (s).
  double duration_s = 0.0;  ///< Length of the averaged period.
  int num_samples = 0;
};

struct InitResult {
  InitStatus status = InitStatus::kWaitingForData;
  /// Why the latest attempt did not succeed (kNone on success or before any attempt).
  InitFailure reason = InitFailure::kNone;
  /// Human-readable state, e.g. "static: waiting for motion" or the failed check.
  std::string message;
  /// Set on success.
  std::optional<InitEstimate> estimate;
  /// Set once a static period was seen.
  std::optional<StaticPrior> static_prior;
  /// Camera time from the first frame to the latest one (s).
  double data_time_s = 0.0;
  int num_keyframes = 0;
  int attempts = 0;
  StageTimes last_attempt_times;
  double total_compute_ms = 0.0;  ///< All attempts.
};

class Initializer {
 public:
  static StatusOr<Initializer> Create(const InitializerOptions& options, const InitializerSensors& sensors);

  /// Frames in strictly increasing camera time, with the IMU received so far (read, not kept); a
  /// bad frame is rejected with a Status and ignored.
  Status AddFrame(const TrackedFrame& frame, const ImuBuffer& imu);

  const InitResult& result() const { return result_; }
  bool done() const { return result_.status == InitStatus::kSucceeded || result_.status == InitStatus::kFailed; }
  /// Forgets all data (options and sensors kept).
  void Reset();

  const InitializerOptions& options() const { return options_; }

 private:
  /// What the stages read of InitializerSensors: camera 0 resolved, and the IMU noise.
  struct SensorModel {
    double focal_length_px = 0.0;
    ImuNoise imu_noise;
    Pose T_b_c;
    double td = 0.0;
  };

  Initializer(const InitializerOptions& options, const SensorModel& sensors) : options_(options), sensors_(sensors) {}

  bool UpdateStatic(const TrackedFrame& frame, const ImuBuffer& imu);
  bool IsKeyframe(const TrackedFrame& frame) const;
  void Attempt(const ImuBuffer& imu);
  /// A sigma gate failed by `sigma / gate`: sets the keyframes without an attempt that follow.
  void BackOff(double sigma_over_gate);
  bool AgreesWith(const InitEstimate& a, const InitEstimate& b) const;

  InitializerOptions options_;
  SensorModel sensors_;
  InitResult result_;
  std::vector<TrackedFrame> window_;
  std::deque<TrackedFrame> recent_frames_;  ///< Frames within the static window.
  std::optional<double> first_frame_t_;
  /// Where ConvergenceOptions::max_data_time_s counts from: the first frame, then each static one.
  std::optional<double> trying_since_t_;
  std::optional<double> last_frame_t_;
  // Running sums over the current static period.
  Eigen::Vector3d static_gyro_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d static_gyro_sq_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d static_accel_sum_ = Eigen::Vector3d::Zero();
  int static_count_ = 0;
  double static_begin_ = 0.0;
  double static_last_imu_t_ = -1e300;
  std::optional<InitEstimate> previous_;
  int agreeing_attempts_ = 0;
  /// Keyframes still to be added before the next attempt (ConvergenceOptions, sigma back-off).
  int keyframes_before_attempt_ = 0;
};

}  // namespace vio
