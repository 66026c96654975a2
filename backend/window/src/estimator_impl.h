#pragma once
// Internal: the state of SlidingWindowEstimator and its steps, split over
//   estimator.cc          public API, input checks, IMU buffer, propagation, failure checks
//   estimator_problem.cc  Ceres problem building, the solve, outlier removal
//   estimator_window.cc   landmark bookkeeping, keyframe test, two-way marginalization

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <ceres/evaluation_callback.h>
#include <ceres/loss_function.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "estimator_types.h"
#include "reprojection_transfer.h"
#include "vio/backend/estimator.h"
#include "vio/backend/linear_prior.h"
#include "vio/backend/pose_manifold.h"

namespace vio {
namespace estimator_internal {

/// A state's constant body rates for the imu-interpolation factors and, during a solve, its
/// capture pose shared by them (refreshed before each evaluation by the solve's callback).
struct StateCapture {
  const FrameState* frame = nullptr;
  InterpolatedObservation rates;  ///< uv unused
  backend_internal::CapturePoseCache cache;
};

/// What the solver reads of EstimatorSensors: camera 0's mean focal length (pixels) and the IMU noise.
struct SensorModel {
  double focal_length_px = 0.0;
  ImuNoise imu_noise;
};

}  // namespace estimator_internal

struct SlidingWindowEstimator::Impl {
  using FrameState = estimator_internal::FrameState;
  using StateCapture = estimator_internal::StateCapture;
  using Landmark = estimator_internal::Landmark;

  Impl(const BackendOptions& options, const estimator_internal::SensorModel& sensors);

  const EstimatorOptions& opts() const { return options.estimator; }

  // --- estimator.cc ---
  Status Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& tracked, const ImuBuffer& imu);
  StatusOr<EstimatorFrameOutput> AddFrame(const TrackedFrame& frame, const ImuBuffer& imu);
  void Reset();
  /// Moves to kFailed; the returned Status carries the message.
  Status Fail(EstimatorFailure reason, const std::string& message);
  /// Gyro reading at time t (interpolated; `imu` must cover t).
  static Eigen::Vector3d GyroAt(const ImuBuffer& imu, double t);
  /// How every preintegration of the window integrates IMU gaps (EstimatorOptions::max_imu_gap_s
  /// and the imu_gap densities); one model for all, so that intervals can be merged.
  ImuGapNoise GapNoise() const;
  /// The prior on T_b_c and td from the initializer's covariances (none when they are all zero).
  StatusOr<std::shared_ptr<const LinearPrior>> CalibrationPrior(const InitEstimate& estimate);
  /// propagated() from the newest state through the samples of `imu` after it.
  void PropagateFromNewest(const ImuBuffer& imu);
  /// Advances propagated() through the samples of `imu` newer than it.
  void Propagate(const ImuBuffer& imu);
  /// Checks the solved window against the bounds; `previous` is the previous newest state before the
  /// solve and `previous_now` the same state after it (nullptr: no jump check).
  Status CheckSolvedState(const FrameState& previous, const FrameState* previous_now);
  EstimatorFrameOutput MakeOutput() const;

  // --- estimator_problem.cc ---
  /// Landmarks that enter the optimization, longest tracks first, at most max_landmarks.
  std::vector<Landmark*> SelectLandmarks();
  void AddStateBlocks(ceres::Problem* problem);
  void AddPriors(ceres::Problem* problem) const;
  /// IMU factor into state k (k >= 1).
  void AddImuFactor(ceres::Problem* problem, size_t k) const;
  /// One reprojection factor per non-host observation on the inverse-depth block `inverse_depth`
  /// (the landmark's own, or its copy in a solve); with `captures` (one per state, must outlive the
  /// problem) the factors share the states' capture poses.
  void AddLandmarkFactors(ceres::Problem* problem, const Landmark& landmark, double* inverse_depth,
                          const std::vector<StateCapture>* captures = nullptr);
  ceres::CostFunction* MakeReprojectionFactor(const estimator_internal::Observation& host,
                                              const estimator_internal::Observation& target, double sqrt_information,
                                              const std::vector<StateCapture>* captures = nullptr) const;
  struct SolveReport {
    bool usable = false;
    std::string message;
    int iterations = 0;
    double solve_ms = 0.0;
    double solve_cpu_ms = 0.0;
    /// Of the newest pose at the solution, when EstimatorOptions::pose_covariance asks for it and
    /// the problem is not rank-deficient there.
    std::optional<PoseCovariance> newest_pose_covariance;
  };
  /// The linear solver's ordering: the landmarks' blocks `inverse_depths` first, then the states.
  std::shared_ptr<ceres::ParameterBlockOrdering> EliminationOrdering(std::vector<double>* inverse_depths);
  SolveReport Solve(const std::vector<Landmark*>& selected);
  /// The solver settings every solve shares (iterations, time cap, tolerance, threads).
  ceres::Solver::Options SolverOptions() const;
  /// Solves `problem` with `options` and reports; `label` names the solve in the failure message.
  static SolveReport RunSolver(const ceres::Solver::Options& options, ceres::Problem* problem, const char* label);
  /// Refines the newest state alone: the window, the landmarks and the calibration held fixed (the
  /// covariance, when asked for, is the whole window's at the refined point).
  SolveReport RefineNewest(const std::vector<Landmark*>& selected);
  /// Problem options whose evaluation callback, for the imu-interpolation model, is `update`.
  ceres::Problem::Options CaptureProblemOptions(ceres::EvaluationCallback* update) const;
  /// Adds every state, prior and IMU factor and the reprojections of `selected` (on the returned
  /// copies of their inverse depths, which must outlive the problem) to `problem`, the window's
  /// gauge on the oldest state.
  std::vector<double> AddWindow(ceres::Problem* problem, const std::vector<Landmark*>& selected,
                                const std::vector<StateCapture>* captures);
  /// NewestPoseCovariance() of the whole window's problem at the current estimate.
  std::optional<PoseCovariance> WindowPoseCovariance(const std::vector<Landmark*>& selected);
  /// The covariance of the newest pose in `problem` at its current values (see
  /// EstimatorOptions::pose_covariance), the landmarks `inverse_depths` (the problem's blocks)
  /// eliminated first; nothing when the problem is rank-deficient (MarginalCovariance).
  std::optional<PoseCovariance> NewestPoseCovariance(const ceres::Problem& problem,
                                                     std::vector<double>* inverse_depths) const;
  void ReintegrateIfNeeded();
  /// Removes observations above outlier_threshold_px and landmarks with implausible depth;
  /// returns the number of observations removed.
  int RemoveOutliers(const std::vector<Landmark*>& selected);
  ceres::Problem::Options ProblemOptions() const;

  // --- estimator_window.cc ---
  /// Adds the frame's features to the landmarks (new ids start new landmarks hosted in `state`).
  void AddObservations(const TrackedFrame& frame, FrameState* state);
  void TriangulateNew();
  /// Re-expresses a triangulated landmark in its second observation, then drops the first.
  void Reanchor(Landmark* landmark);
  /// Removes every observation in `frame`; landmarks it hosted move to their next observation.
  void DropObservationsOf(const FrameState* frame);
  bool SecondNewestIsKeyframe() const;
  Status MarginalizeOldest();
  Status MarginalizeSecondNewest();
  /// What a frame's marginalization was and how long it took (wall-clock ms).
  struct MarginalizationStep {
    MarginalizationKind kind = MarginalizationKind::kNone;
    double ms = 0.0;
  };
  /// The oldest keyframe when the second-newest is a keyframe, else the second-newest frame; a
  /// failure fails the estimator.
  Status RunMarginalization(bool second_newest_is_keyframe, MarginalizationStep* step);
  /// Marginalizes `dropped` out of `problem` (which holds every prior): the priors touching them
  /// are replaced by the result.
  Status ReplacePriors(const ceres::Problem& problem, const std::vector<double*>& dropped);
  /// Marginalizes `blocks` out of the priors that touch them (no other factor involved).
  Status MarginalizeOutOfPriors(const std::vector<double*>& blocks);

  BackendOptions options;
  estimator_internal::SensorModel sensors;

  EstimatorStatus status = EstimatorStatus::kNotStarted;
  EstimatorFailure failure = EstimatorFailure::kNone;
  std::string failure_message;

  std::deque<std::unique_ptr<FrameState>> frames;
  estimator_internal::LandmarkMap landmarks;
  PoseBlock extrinsic = ToPoseBlock(Pose());
  double td = 0.0;
  /// Independent priors (the calibration prior of Start() and what marginalization left); a
  /// marginalization consumes exactly those that touch the dropped blocks.
  std::vector<std::shared_ptr<const LinearPrior>> priors;
  int weak_frames = 0;

  std::optional<PropagatedState> propagated;
  std::optional<ImuSample> propagated_last_sample;

  PoseManifold pose_manifold;
  /// On the oldest state in every solve (the window's gauge).
  estimator_internal::GaugeFixedPoseManifold gauge_manifold;
  std::unique_ptr<ceres::LossFunction> loss;
};

}  // namespace vio
