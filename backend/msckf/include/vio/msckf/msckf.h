#pragma once
// Multi-camera MSCKF (Eckenhoff, Geneva & Huang, "mc-VINS"): an error-state EKF over the IMU
// state, stochastic clones at base-camera (camera 0) times and, per camera, online extrinsic T_b_ci,
// time offset td_i and intrinsics (raw-pixel measurements through the camera's distortion model).
// State, layout and the one perturbation convention: vio/msckf/state.h. Eigen only.
//
// Per base frame (AddFrame):
//   1. the IMU state and covariance are propagated to the frame's IMU time t_cam + td_0
//      (vio/msckf/propagation.h; the IMU as preintegrated deltas);
//   2. the IMU pose is cloned; the clone stands for the pose at the true t_cam + td_0, so its
//      Jacobian with respect to td_0 (angular rate, velocity; eq. 12-13) enters the covariance;
//   3. the frame's observations join their tracks; tracks lost in this frame, tracks seen in
//      MsckfOptions::max_clones clones, and, when the window is full, tracks seen in the oldest
//      clone are used: triangulated (vio/msckf/triangulation.h), linearized (vio/msckf/measurement.h;
//      non-base cameras' poses interpolated between the bounding clones, vio/msckf/interpolation.h),
//      projected onto the left null space of their point Jacobian, gated by a chi-square test,
//      stacked, compressed by QR and applied in one EKF update (vio/msckf/update.h);
//   4. the oldest clone is marginalized when there are more than max_clones (its rows and columns
//      dropped once its features have been used).
// At a standstill (MsckfOptions::zupt_enabled; detected after step 1: camera 0's median feature
// motion since the previous base frame below zupt_max_disparity_px and the zero-velocity measurement
// inside its chi-square gate) steps 2-4 are replaced by the zero-velocity update (vio/msckf/zupt.h):
// no clone is taken and the frame's features are not stored, so the window keeps the clones from
// before the stop (they have parallax) instead of filling with clones at one place, where no feature
// triangulates and the filter would fail for lack of updates. The next moving frame is cloned as
// usual and its tracks continue from their observations before the stop. Yaw and global position
// stay unobservable: the gravity rows' Jacobian -[R^T g]_x has rotation about g in its null space.
// Observations of other cameras (FeatureObservation::camera > 0) are kept until a clone follows
// their exposure; their pose is then interpolated, times the IMU's correction of the interpolation
// (msckf::InterpolationCorrection, computed once when the later clone is taken and then held
// fixed): the plain SO(3) x R3 interpolation misses the motion's curvature between clones (0.2 mm,
// 0.02 deg rms on EuRoC V1_01 motion), which biased a second camera's extrinsic translation by
// 2 cm, 11 sigma, with noise-free pixels.
//
// Observability: first-estimate Jacobians (MsckfOptions::first_estimate_jacobians, default on).
// The transition matrix of each interval is evaluated at the first estimates of its two end
// states (the start's value when it was propagated, before any update; the end's propagated
// value), and the measurement Jacobians at each clone's value when it was taken. Then the
// linearized system keeps the four unobservable directions (global position, yaw about gravity)
// unobservable, and the filter gains no spurious information along them.
//
// Start() takes the initializer's InitEstimate: the filter starts at the oldest hand-off keyframe
// whose tracked frame is given, with that keyframe's state, the estimate's calibration of camera 0
// and its covariances (zero ones replaced by the MsckfOptions priors), then runs the given frames
// up to the newest keyframe. Other cameras start from their configured calibration.
//
// Output: EstimatorFrameOutput with every camera's calibration (intrinsics when estimated) and
// the IMU pose covariance; solve_ms / solve_cpu_ms (wall / processor time) cover the whole filter
// step of a base frame (propagation, cloning, update, marginalization); num_landmarks counts the
// features used in the update, num_outliers_removed those the chi-square gate rejected.
//
// Failure (status() kFailed, until Reset()): a non-finite state or covariance, |bg| or |ba| beyond
// bounds, an IMU gap, or MsckfOptions::max_frames_without_update base frames in a row in which
// no feature passed the gate (a zero-velocity update counts as an update). Never a NaN state: the
// check runs after every update.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vio/core/calibration.h"
#include "vio/core/estimator_interface.h"
#include "vio/core/imu.h"
#include "vio/core/status.h"
#include "vio/msckf/options.h"

namespace vio {

/// The cameras (camera 0 is the base camera: clones at its stamps) and the IMU noise.
struct MsckfSensors {
  std::vector<CameraCalibration> cameras;
  ImuNoise imu_noise;

  Status Validate() const;
};

/// A snapshot of the filter for tests and tools.
struct MsckfSnapshot {
  double t_imu = 0.0;
  Pose T_w_b;
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  std::vector<Pose> T_b_c;                  ///< per camera
  std::vector<double> td;                   ///< per camera (s)
  std::vector<Eigen::VectorXd> intrinsics;  ///< per camera, camera.h's order
  /// Covariance of the IMU pose's error [dtheta (body), dp_w_b] (vio/msckf/state.h, PoseCovariance).
  PoseCovariance pose_covariance = PoseCovariance::Zero();
  int num_clones = 0;
  int state_dim = 0;
  int zero_velocity_updates = 0;  ///< since Start() (MsckfOptions::zupt_enabled)
};

class MsckfEstimator final : public Estimator {
 public:
  static StatusOr<MsckfEstimator> Create(const MsckfOptions& options, const MsckfSensors& sensors);

  MsckfEstimator(MsckfEstimator&&) noexcept;
  MsckfEstimator& operator=(MsckfEstimator&&) noexcept;
  ~MsckfEstimator() override;

  Status Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& frames, const ImuBuffer& imu) override;
  /// A base-camera frame (TrackedFrame::camera 0) propagates, clones and updates; a frame of
  /// another camera only stores its observations (the output is then the current state). Every
  /// feature's FeatureObservation::camera must equal the frame's camera.
  StatusOr<EstimatorFrameOutput> AddFrame(const TrackedFrame& frame, const ImuBuffer& imu) override;
  void Propagate(const ImuBuffer& imu) override;

  EstimatorStatus status() const override;
  EstimatorFailure failure() const override;
  const std::string& failure_message() const override;
  const std::optional<PropagatedState>& propagated() const override;
  /// t_cam + td of `camera`.
  double RequiredImuTime(int camera, double t_cam) const override;
  void Reset() override;
  /// Every camera of its sensors.
  int max_cameras() const override;

  /// The current estimate (unset unless tracking).
  std::optional<MsckfSnapshot> Snapshot() const;

 private:
  struct Impl;
  explicit MsckfEstimator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vio
