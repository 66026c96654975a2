#pragma once
// Monocular sliding-window visual-inertial estimator (Ceres), with online camera-IMU extrinsic and
// time-offset refinement and two-way marginalization (Yang & Shen, VII; Qin & Shen, VINS-Mono).
//
// State: a window of up to EstimatorOptions::window_size keyframes, each with pose T_w_b and
// speed-bias [v_w_b, bg, ba] at IMU time t_cam + td_ref (td_ref: the td estimate when the frame
// entered the window); landmarks as inverse depth anchored in the first state that observes
// them; one extrinsic T_b_c and one td block. w is the gravity-aligned world of the initializer
// (z up, gravity [0, 0, -g]). Factor layouts: vio/backend/parameter_blocks.h.
//
// Every new frame enters the window as the newest state (predicted by the IMU), new landmarks are
// triangulated (multi-view DLT, minimum ray angle and depth checks), and the window_size + 1
// states are optimized (Ceres, DENSE_SCHUR with the inverse depths eliminated first, robust loss,
// bounded iterations and time). The optimization holds the oldest state's position and yaw about
// gravity: nothing in the window (IMU, images, the prior, which keeps no information along them)
// observes these 4 directions, and left free every solve moves the whole window along them by an
// amount only the solver's damping decides, which accumulates into yaw and position drift (on
// rendered EuRoC V1_01 motion the heading error tracked the summed moves of the oldest state with
// correlation 0.99). Observations above the outlier threshold and landmarks at
// implausible depths are then removed. Then, if the window is full:
//   * the second-newest frame is a keyframe (enough parallax against the third-newest, or too few
//     common features): the oldest keyframe is marginalized into a linear prior (Schur complement,
//     first-estimate Jacobians; vio/backend/marginalization.h) together with the landmarks it
//     hosts that are no longer tracked; the tracked ones move their inverse depth to their next
//     observation and give up the host observation, so no measurement is counted twice;
//   * otherwise the second-newest frame's visual measurements are dropped (landmarks it hosted
//     move to the newest frame) and its IMU preintegration is merged into the next one; prior
//     information on its blocks is marginalized out of the prior.
// With EstimatorOptions::motion_only_non_keyframes (the default) the keyframe test runs before the
// optimization instead: when the second-newest frame is not a keyframe it is merged away as above
// first, and only the newest state is refined (pose and speed-bias, against the IMU factor from
// the keyframe before it and its reprojections of the fixed landmarks, calibration fixed); the
// whole window is optimized, and the oldest keyframe marginalized, only for frames that follow a
// keyframe.
// Start() seeds the prior with the initializer's covariances of T_b_c and td (see
// EstimatorOptions::calibration_prior_from_initializer).
//
// Data flow: the estimator holds no IMU; the caller owns an ImuBuffer (in the pipeline,
// VioPipeline's) and passes it to Start(), AddFrame() and Propagate(). AddFrame() in strictly
// increasing camera time, once the IMU reaches RequiredImuTime(0, t_cam); a frame whose IMU has not
// arrived yet is rejected with a Status and nothing changes (the caller may retry later). Start()
// hands over the initializer's window. The estimator has no threads, no I/O, no globals.
//
// Failure policy: implausible bias, pose or velocity jumps, too few tracked landmarks, a solver
// failure, or an IMU gap longer than EstimatorOptions::max_bridged_imu_gap_s move the estimator to
// EstimatorStatus::kFailed with a named reason (shorter gaps are bridged: integrated with
// inflated noise, see EstimatorOptions::max_imu_gap_s); it then ignores frames until Reset() (the caller
// re-initializes). Bad input (non-finite or out-of-order frames; samples are checked by
// ImuBuffer::Add) is rejected with a Status and changes nothing.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vio/backend/options.h"
#include "vio/core/calibration.h"
#include "vio/core/estimator_interface.h"
#include "vio/core/imu.h"
#include "vio/core/init_estimate.h"
#include "vio/core/status.h"
#include "vio/core/tracked_frame.h"

namespace vio {

/// What the estimator knows about the sensors. The sliding window is monocular: it reads camera 0
/// only, whose mean focal length converts pixel sigmas and thresholds to the normalized image
/// plane; that camera's T_b_c and td are not read (Start() takes them from the initializer).
struct EstimatorSensors {
  /// Exactly one camera: Validate() rejects an empty list, and more than one camera with a message
  /// saying that the sliding window is monocular.
  std::vector<CameraCalibration> cameras;
  ImuNoise imu_noise;

  Status Validate() const;
};

class SlidingWindowEstimator final : public Estimator {
 public:
  static StatusOr<SlidingWindowEstimator> Create(const BackendOptions& options, const EstimatorSensors& sensors);

  SlidingWindowEstimator(SlidingWindowEstimator&&) noexcept;
  SlidingWindowEstimator& operator=(SlidingWindowEstimator&&) noexcept;
  ~SlidingWindowEstimator() override;

  /// Starts from the initializer's estimate. `frames` are the tracked frames of (at least) the
  /// estimate's keyframes, matched by time (TrackedFrame::t == KeyframeState::t_cam); the newest
  /// EstimatorOptions::window_size keyframes form the window, their landmarks come from
  /// InitEstimate::points_w. `imu` must already cover the keyframes.
  Status Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& frames, const ImuBuffer& imu) override;

  /// Adds the next frame (after the newest state), optimizes and marginalizes. While not tracking
  /// this returns an error Status. A frame with no features is accepted (IMU only, merged into the
  /// next frame) and counts as a weak frame (EstimatorOptions::max_weak_frames). When the frame
  /// makes the estimator fail, the error Status carries failure_message() and status() is kFailed.
  /// Features must be ordered by strictly increasing id with finite coordinates and velocities.
  /// `imu` must hold the samples from the newest state's IMU time (preintegrations keep their own).
  StatusOr<EstimatorFrameOutput> AddFrame(const TrackedFrame& frame, const ImuBuffer& imu) override;
  /// Advances propagated() through the samples of `imu` newer than it.
  void Propagate(const ImuBuffer& imu) override;

  EstimatorStatus status() const override;
  EstimatorFailure failure() const override;
  /// Human-readable detail of the failure (empty while tracking).
  const std::string& failure_message() const override;
  /// The newest state propagated with the IMU to the latest sample (unset unless tracking).
  const std::optional<PropagatedState>& propagated() const override;
  /// IMU time (t_cam + td) that the latest IMU sample must reach before AddFrame(t_cam).
  double RequiredImuTime(int camera, double t_cam) const override;

  /// Forgets the window and the prior (options and sensors kept).
  void Reset() override;
  /// 1: monocular; frames of another camera are rejected.
  int max_cameras() const override { return 1; }

 private:
  struct Impl;
  explicit SlidingWindowEstimator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vio
