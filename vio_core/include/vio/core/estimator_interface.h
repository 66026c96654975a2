#pragma once
// What the pipeline (vio/backend/pipeline.h) asks of an estimator: the sliding window of
// backend/window implements it (vio/backend/estimator.h), the MSCKF of backend/msckf will.
// It lives in vio_core, beside the measurement (TrackedFrame) and the initializer's hand-off
// (InitEstimate) it takes, so that an estimator target needs vio_core and its solver only.
//
// Contract. The estimator holds no IMU: the caller owns one ImuBuffer (vio/core/imu_buffer.h; in
// the pipeline, VioPipeline's) and gives it to every call that reads IMU, keeping in it the samples
// from the newest state's IMU time on. Start() hands over the initializer's window once the IMU
// covers it; then AddFrame() in strictly increasing camera time (per camera), once the IMU reaches
// RequiredImuTime(camera, t_cam); Propagate() after new samples. A failure (status() kFailed, failure()
// names why) holds until Reset(), after which the caller re-initializes. Bad input is rejected
// with a Status and changes nothing. No threads, no I/O, no globals; one estimator is not
// thread-safe.
//
// Cameras. The estimator's sensors hold a list of cameras (EstimatorSensors::cameras, camera 0 the
// base camera); max_cameras() says how many of them it can read, and its Create() rejects more
// with a message saying so (the sliding window is monocular: 1). Every frame carries the index of
// the camera it comes from (TrackedFrame::camera, the same index as FeatureObservation::camera).
// With several cameras the caller gives the frames of all cameras in one sequence ordered by
// camera time (strictly increasing per camera; frames of different cameras may share a stamp,
// then camera 0 first); each frame waits until the IMU reaches RequiredImuTime(camera, t_cam),
// which accounts for that camera's td. The initializer's hand-off (Start) holds camera-0 frames only. A
// multi-camera estimator takes its states (clones) at camera-0 times and places the other
// cameras' exposures between them (e.g. the MSCKF's interpolation between the two bounding
// clones); every AddFrame() returns the newest estimate, i.e. the state at the newest camera-0
// frame, with every camera's calibration in EstimatorFrameOutput::cameras.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vio/core/imu.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/init_estimate.h"
#include "vio/core/preintegration.h"
#include "vio/core/se3.h"
#include "vio/core/status.h"
#include "vio/core/tracked_frame.h"

namespace vio {

enum class EstimatorStatus { kNotStarted, kTracking, kFailed };
/// "not_started" / "tracking" / "failed".
std::string ToString(EstimatorStatus status);

/// Why the estimator failed (kNone while tracking).
enum class EstimatorFailure {
  kNone,
  kTooFewTracks,     ///< Too few usable landmarks (e.g. EstimatorOptions::min_tracked_landmarks).
  kImuGap,           ///< IMU gap longer than allowed between two states.
  kSolverFailed,     ///< The solver reported failure or a non-finite state.
  kBiasImplausible,  ///< |ba| or |bg| beyond the configured bounds.
  kStateJump,        ///< Position / rotation / velocity change between solves beyond bounds.
};
/// snake_case, e.g. "too_few_tracks".
std::string ToString(EstimatorFailure failure);

/// Which marginalization the last frame caused.
enum class MarginalizationKind { kNone, kOldest, kSecondNewest };

/// One camera's calibration as the estimator holds it after a frame.
struct CameraEstimate {
  int camera = 0;   ///< Index into the estimator's camera list (as FeatureObservation::camera).
  Pose T_b_c;       ///< Camera in IMU body frame: p_b = T_b_c * p_c.
  double td = 0.0;  ///< Time offset (s): an image stamped t_cam was taken at IMU time t_cam + td.
  /// The camera model's parameters in vio/core/camera.h's order, set only when the estimator
  /// refines them online (unset: the sensors' intrinsics are used as given).
  std::optional<Eigen::VectorXd> intrinsics;
};

/// Covariance of T_w_b in the error state [dtheta, dp] (rows and columns 0-2 rotation in rad,
/// 3-5 position in m), perturbed as R_w_b = R_w_b_est * Exp(dtheta) (rotation error in the body
/// frame, on the right) and p_w_b = p_w_b_est + dp (position error in the world frame).
using PoseCovariance = Eigen::Matrix<double, 6, 6>;

/// The estimate after one AddFrame().
struct EstimatorFrameOutput {
  double t_cam = 0.0;  ///< camera-clock stamp (s) of the state's camera-0 frame
  double t_imu = 0.0;  ///< IMU time of the state: t_cam + camera 0's td
  Pose T_w_b;
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  /// Calibration of every camera the estimator reads, ordered by camera index, camera 0 first
  /// (never empty once an estimate exists).
  std::vector<CameraEstimate> cameras;
  /// Covariance of T_w_b (see PoseCovariance for the convention): the filter's at every frame; the
  /// sliding window's only with EstimatorOptions::pose_covariance (the solved window's, per frame,
  /// conditional on the window's oldest position and yaw).
  std::optional<PoseCovariance> pose_covariance;
  MarginalizationKind marginalization = MarginalizationKind::kNone;
  int num_landmarks = 0;         ///< landmarks in the optimization
  int num_outliers_removed = 0;  ///< observations removed after this solve
  int solver_iterations = 0;
  double solve_ms = 0.0;  ///< wall-clock of the solve
  /// Processor time of the solve (std::clock): equals solve_ms on an otherwise idle core, and
  /// stays meaningful when other processes share the CPU.
  double solve_cpu_ms = 0.0;
  double marginalization_ms = 0.0;
  double total_ms = 0.0;  ///< the whole AddFrame()

  /// Camera 0's calibration (the base camera; CHECKs that `cameras` is not empty).
  const CameraEstimate& camera0() const;
};

/// An IMU-rate propagation of the newest state (between frames).
struct PropagatedState {
  double t_imu = 0.0;
  NavState state;
};

class Estimator {
 public:
  virtual ~Estimator() = default;

  /// Starts from the initializer's estimate; `frames` hold (at least) its keyframes' tracked frames,
  /// `imu` covers their IMU times.
  virtual Status Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& frames, const ImuBuffer& imu) = 0;
  /// The next frame, with `imu` from the newest state on; an error Status when not tracking, on
  /// bad input, when the IMU has not reached the frame (kUnavailable), or when the frame fails it.
  virtual StatusOr<EstimatorFrameOutput> AddFrame(const TrackedFrame& frame, const ImuBuffer& imu) = 0;
  /// Advances propagated() through the samples of `imu` newer than it (nothing unless tracking).
  virtual void Propagate(const ImuBuffer& imu) = 0;

  virtual EstimatorStatus status() const = 0;
  virtual EstimatorFailure failure() const = 0;
  /// Human-readable detail of the failure (empty while tracking).
  virtual const std::string& failure_message() const = 0;
  /// The newest state propagated with the IMU to the latest sample (unset unless tracking).
  virtual const std::optional<PropagatedState>& propagated() const = 0;
  /// IMU time that the latest IMU sample must reach before AddFrame() of `camera`'s frame at t_cam.
  virtual double RequiredImuTime(int camera, double t_cam) const = 0;
  /// Forgets the state (options and sensors kept).
  virtual void Reset() = 0;
  /// How many cameras this estimator reads (1: monocular, camera 0 only).
  virtual int max_cameras() const = 0;
};

}  // namespace vio
