#include "vio/backend/estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "estimator_impl.h"
#include "vio/core/so3.h"
#include "vio/core/time.h"

namespace vio {
namespace {

using estimator_internal::FrameState;

// Two camera stamps closer than this (s) name the same frame (Start() matching).
constexpr double kSameStampTolerance = 1e-6;
// A gap of exactly max_bridged_imu_gap_s is bridged although its length, a difference of stamps
// converted from int64 ns, may exceed the bound by rounding (s).
constexpr double kGapTolerance = 1e-6;

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::string Seconds(double t) {
  std::ostringstream out;
  out.precision(9);
  out << std::fixed << t << " s";
  return out.str();
}

std::unique_ptr<ceres::LossFunction> MakeLoss(const EstimatorOptions& o) {
  // The residuals are whitened (pixel sigmas): the scale is loss_scale_px in those units.
  const double scale = o.loss_scale_px / o.pixel_sigma;
  if (o.robust_loss == RobustLoss::kCauchy) return std::make_unique<ceres::CauchyLoss>(scale);
  return std::make_unique<ceres::HuberLoss>(scale);
}

Status CheckFeatures(const TrackedFrame& frame) {
  for (size_t i = 0; i < frame.features.size(); ++i) {
    const FeatureObservation& f = frame.features[i];
    if (!f.normalized.allFinite() || !f.velocity.allFinite()) {
      return Status::Error("frame at " + Seconds(frame.t) + ": feature " + std::to_string(f.id) +
                           " has a non-finite normalized position or velocity");
    }
    if (i > 0 && f.id <= frame.features[i - 1].id) {
      return Status::Error("frame at " + Seconds(frame.t) + ": feature ids are not strictly increasing (" +
                           std::to_string(frame.features[i - 1].id) + " then " + std::to_string(f.id) + ")");
    }
  }
  return Status::Ok();
}

// One midpoint step of the navigation state over [a.t, b.t].
void IntegrateStep(const ImuSample& a, const ImuSample& b, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba,
                   NavState* s) {
  const double dt = b.t - a.t;
  const Eigen::Quaterniond q0 = s->q_w_b;
  const Eigen::Quaterniond q1 = (q0 * so3::ExpQuaternion((0.5 * (a.gyro + b.gyro) - bg) * dt)).normalized();
  const Eigen::Vector3d acc_w = 0.5 * (q0 * (a.accel - ba) + q1 * (b.accel - ba)) + GravityWorld();
  s->p_w_b += s->v_w_b * dt + 0.5 * acc_w * dt * dt;
  s->v_w_b += acc_w * dt;
  s->q_w_b = q1;
}

}  // namespace

Status EstimatorSensors::Validate() const {
  if (cameras.size() > 1) {
    return Status::Error("estimator sensors.cameras holds " + std::to_string(cameras.size()) +
                         " cameras: the sliding-window estimator is monocular (camera 0 only); give it one camera "
                         "or choose a multi-camera estimator");
  }
  if (Status s = ValidateCameras(cameras, 1, "estimator sensors.cameras"); !s.ok()) return s;
  if (Status s = imu_noise.Validate(); !s.ok()) return Status::Error("estimator sensors: " + s.message());
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// Impl: input, IMU and failure handling.

SlidingWindowEstimator::Impl::Impl(const BackendOptions& o, const estimator_internal::SensorModel& s)
    : options(o), sensors(s), loss(MakeLoss(o.estimator)) {}

Status SlidingWindowEstimator::Impl::Fail(EstimatorFailure reason, const std::string& message) {
  status = EstimatorStatus::kFailed;
  failure = reason;
  failure_message = ToString(reason) + ": " + message;
  propagated.reset();
  LOG(WARNING) << "estimator failed: " << failure_message;
  return Status::Error("estimator failed: " + failure_message, StatusCode::kFailed);
}

void SlidingWindowEstimator::Impl::Reset() {
  status = EstimatorStatus::kNotStarted;
  failure = EstimatorFailure::kNone;
  failure_message.clear();
  frames.clear();
  landmarks.clear();
  extrinsic = ToPoseBlock(Pose());
  td = 0.0;
  priors.clear();
  weak_frames = 0;
  propagated.reset();
  propagated_last_sample.reset();
}

Eigen::Vector3d SlidingWindowEstimator::Impl::GyroAt(const ImuBuffer& imu, double t) {
  const std::optional<ImuSample> sample = imu.SampleAt(t);
  CHECK(sample) << "GyroAt(" << t << "): the IMU does not cover it";
  return sample->gyro;
}

void SlidingWindowEstimator::Impl::PropagateFromNewest(const ImuBuffer& imu) {
  const FrameState& newest = *frames.back();
  propagated = PropagatedState{newest.t_imu(), newest.nav_state()};
  propagated_last_sample = imu.SampleAt(newest.t_imu());
  Propagate(imu);
}

void SlidingWindowEstimator::Impl::Propagate(const ImuBuffer& imu) {
  if (!propagated || !propagated_last_sample) return;
  const FrameState& newest = *frames.back();
  for (auto it = imu.After(propagated_last_sample->t); it != imu.end(); ++it) {
    IntegrateStep(*propagated_last_sample, *it, newest.bg(), newest.ba(), &propagated->state);
    propagated->t_imu = it->t;
    propagated_last_sample = *it;
  }
}

Status SlidingWindowEstimator::Impl::Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& tracked,
                                           const ImuBuffer& imu) {
  if (status != EstimatorStatus::kNotStarted) {
    return Status::Error("estimator Start(): already " + ToString(status) + "; call Reset() first");
  }
  if (estimate.keyframes.size() < 2) return Status::Error("estimator Start(): the estimate has fewer than 2 keyframes");
  if (!std::isfinite(estimate.td) || !estimate.T_b_c.p().allFinite() || !estimate.T_b_c.q().coeffs().allFinite() ||
      !estimate.bg.allFinite() || !estimate.ba.allFinite()) {
    return Status::Error("estimator Start(): non-finite extrinsic, time offset or biases in the estimate");
  }
  const size_t count = std::min<size_t>(estimate.keyframes.size(), static_cast<size_t>(opts().window_size));
  const std::vector<KeyframeState> keyframes(estimate.keyframes.end() - count, estimate.keyframes.end());
  std::vector<const TrackedFrame*> matched;
  for (size_t k = 0; k < keyframes.size(); ++k) {
    const KeyframeState& kf = keyframes[k];
    if (!kf.T_w_b.p().allFinite() || !kf.T_w_b.q().coeffs().allFinite() || !kf.v_w_b.allFinite() ||
        !std::isfinite(kf.t_cam)) {
      return Status::Error("estimator Start(): keyframe " + std::to_string(k) + " is not finite");
    }
    if (k > 0 && kf.t_cam <= keyframes[k - 1].t_cam) {
      return Status::Error("estimator Start(): keyframe times are not strictly increasing at " + Seconds(kf.t_cam));
    }
    const auto it = std::find_if(tracked.begin(), tracked.end(),
                                 [&](const TrackedFrame& f) { return std::abs(f.t - kf.t_cam) < kSameStampTolerance; });
    if (it == tracked.end()) {
      return Status::Error("estimator Start(): no tracked frame for the keyframe at " + Seconds(kf.t_cam));
    }
    if (Status s = CheckFeatures(*it); !s.ok()) return Status::Error("estimator Start(): " + s.message());
    matched.push_back(&*it);
  }
  const double t_first = keyframes.front().t_cam + estimate.td;
  const double t_last = keyframes.back().t_cam + estimate.td;
  if (!imu.Covers(t_first) || !imu.Covers(t_last)) {
    return Status::Error("estimator Start(): the IMU buffer does not cover the keyframes' IMU times [" +
                         Seconds(t_first) + ", " + Seconds(t_last) + "]");
  }
  if (const double gap = imu.LongestGap(t_first, t_last); gap > opts().max_imu_gap_s) {
    return Status::Error("estimator Start(): IMU gap of " + Seconds(gap) + " within the keyframes");
  }

  td = estimate.td;
  extrinsic = ToPoseBlock(estimate.T_b_c);
  for (size_t k = 0; k < keyframes.size(); ++k) {
    auto state = std::make_unique<FrameState>();
    state->t_cam = keyframes[k].t_cam;
    state->td_ref = td;
    state->pose = ToPoseBlock(keyframes[k].T_w_b);
    state->speed_bias << keyframes[k].v_w_b, estimate.bg, estimate.ba;
    state->gyro = GyroAt(imu, state->t_imu());
    state->num_features = static_cast<int>(matched[k]->features.size());
    if (k > 0) {
      const double t0 = frames.back()->t_imu();
      StatusOr<ImuPreintegration> pre = ImuPreintegration::Create(
          imu.Slice(t0, state->t_imu()), t0, state->t_imu(), sensors.imu_noise, estimate.bg, estimate.ba, GapNoise());
      if (!pre.ok()) {
        frames.clear();
        return Status::Error("estimator Start(): " + pre.status().message());
      }
      state->preintegration = std::make_shared<ImuPreintegration>(std::move(pre).value());
    }
    frames.push_back(std::move(state));
    AddObservations(*matched[k], frames.back().get());
  }
  // Landmarks the initializer triangulated start from its points; the others are triangulated here.
  const Pose T_b_c = FromPoseBlock(extrinsic.data());
  for (auto& [id, landmark] : landmarks) {
    const auto point = estimate.points_w.find(id);
    if (point == estimate.points_w.end()) continue;
    const estimator_internal::Ray host =
        estimator_internal::ObservationRay(landmark.observations.front(), T_b_c, td, opts().reprojection_model);
    const double depth = (host.T_w_c.Inverse() * point->second).z();
    if (depth >= opts().min_depth_m && depth <= opts().max_depth_m) {
      landmark.inverse_depth = 1.0 / depth;
      landmark.triangulated = true;
    }
  }
  TriangulateNew();
  if (opts().calibration_prior_from_initializer) {
    StatusOr<std::shared_ptr<const LinearPrior>> calibration_prior = CalibrationPrior(estimate);
    if (!calibration_prior.ok()) return Status::Error("estimator Start(): " + calibration_prior.status().message());
    if (*calibration_prior) priors.push_back(*calibration_prior);
  }
  status = EstimatorStatus::kTracking;
  PropagateFromNewest(imu);
  return Status::Ok();
}

ImuGapNoise SlidingWindowEstimator::Impl::GapNoise() const {
  ImuGapNoise gap;
  gap.min_interval_s = opts().max_imu_gap_s;
  gap.gyro_noise_density = opts().imu_gap_gyro_noise_density;
  gap.accel_noise_density = opts().imu_gap_accel_noise_density;
  return gap;
}

StatusOr<std::shared_ptr<const LinearPrior>> SlidingWindowEstimator::Impl::CalibrationPrior(
    const InitEstimate& estimate) {
  // Rows of the square-root information of each positive-definite covariance block.
  struct Part {
    Eigen::MatrixXd covariance;
    int column;  ///< first tangent column: [dp (0-2), dtheta (3-5)] of T_b_c, then td (6)
  };
  std::vector<Part> parts;
  if (opts().estimate_extrinsic) {
    parts.push_back({estimate.p_b_c_covariance, 0});
    parts.push_back({estimate.R_b_c_covariance, 3});
  }
  if (opts().estimate_td) parts.push_back({Eigen::MatrixXd::Constant(1, 1, estimate.td_variance), 6});
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(0, 7);
  for (const Part& part : parts) {
    if (!part.covariance.allFinite()) return Status::Error("initializer covariance is not finite");
    if (part.covariance.isZero(0.0)) continue;
    const Eigen::LLT<Eigen::MatrixXd> llt(part.covariance.inverse());
    if (llt.info() != Eigen::Success || !part.covariance.inverse().allFinite()) {
      return Status::Error("initializer covariance of the calibration is not positive definite");
    }
    const Eigen::MatrixXd rows = llt.matrixU();  // U^T U = covariance^-1
    J.conservativeResize(J.rows() + rows.rows(), Eigen::NoChange);
    J.bottomRows(rows.rows()).setZero();
    J.bottomRows(rows.rows()).middleCols(part.column, rows.cols()) = rows;
  }
  if (J.rows() == 0) return std::shared_ptr<const LinearPrior>();
  std::vector<PriorBlock> blocks(2);
  blocks[0].values = extrinsic.data();
  blocks[0].type = PriorBlockType::kPose;
  blocks[0].x0 = extrinsic;
  blocks[1].values = &td;
  blocks[1].x0 = Eigen::VectorXd::Constant(1, td);
  StatusOr<LinearPrior> result = LinearPrior::Create(std::move(blocks), J, Eigen::VectorXd::Zero(J.rows()));
  if (!result.ok()) return result.status();
  return std::make_shared<const LinearPrior>(std::move(result).value());
}

Status SlidingWindowEstimator::Impl::CheckSolvedState(const FrameState& previous, const FrameState* previous_now) {
  for (const auto& f : frames) {
    if (!f->pose.allFinite() || !f->speed_bias.allFinite()) {
      return Fail(EstimatorFailure::kSolverFailed, "non-finite state at " + Seconds(f->t_cam));
    }
  }
  if (!extrinsic.allFinite() || !std::isfinite(td)) {
    return Fail(EstimatorFailure::kSolverFailed, "non-finite extrinsic or time offset");
  }
  const FrameState& newest = *frames.back();
  if (newest.bg().norm() > opts().max_gyro_bias) {
    return Fail(EstimatorFailure::kBiasImplausible, "|bg| = " + std::to_string(newest.bg().norm()) + " rad/s");
  }
  if (newest.ba().norm() > opts().max_accel_bias) {
    return Fail(EstimatorFailure::kBiasImplausible, "|ba| = " + std::to_string(newest.ba().norm()) + " m/s^2");
  }
  if (previous_now != nullptr) {
    const double dp = (previous_now->T_w_b().p() - previous.T_w_b().p()).norm();
    const double dr = so3::AngularDistance(previous_now->T_w_b().q(), previous.T_w_b().q()) * 180.0 / M_PI;
    const double dv = (previous_now->v_w_b() - previous.v_w_b()).norm();
    if (dp > opts().max_position_jump_m || dr > opts().max_rotation_jump_deg || dv > opts().max_velocity_jump_m_s) {
      return Fail(EstimatorFailure::kStateJump, "the state at " + Seconds(previous.t_cam) + " moved by " +
                                                    std::to_string(dp) + " m, " + std::to_string(dr) + " deg, " +
                                                    std::to_string(dv) + " m/s in one solve");
    }
  }
  return Status::Ok();
}

EstimatorFrameOutput SlidingWindowEstimator::Impl::MakeOutput() const {
  const FrameState& newest = *frames.back();
  EstimatorFrameOutput out;
  out.t_cam = newest.t_cam;
  out.t_imu = newest.t_imu();
  out.T_w_b = newest.T_w_b();
  out.v_w_b = newest.v_w_b();
  out.bg = newest.bg();
  out.ba = newest.ba();
  CameraEstimate camera;
  camera.T_b_c = FromPoseBlock(extrinsic.data());
  camera.td = td;
  out.cameras = {camera};
  return out;
}

StatusOr<EstimatorFrameOutput> SlidingWindowEstimator::Impl::AddFrame(const TrackedFrame& frame, const ImuBuffer& imu) {
  const auto start_time = std::chrono::steady_clock::now();
  if (status != EstimatorStatus::kTracking) {
    return Status::Error("estimator AddFrame(): not tracking (" + ToString(status) +
                             (status == EstimatorStatus::kFailed ? ", " + failure_message + "; call Reset()" : "") +
                             ")",
                         status == EstimatorStatus::kFailed ? StatusCode::kFailed : StatusCode::kInvalidArgument);
  }
  if (!std::isfinite(frame.t)) return Status::Error("estimator AddFrame(): frame time is not finite");
  if (frame.camera != 0) {
    return Status::Error("estimator AddFrame(): frame of camera " + std::to_string(frame.camera) +
                         ": the sliding-window estimator is monocular (camera 0 only)");
  }
  const FrameState& last = *frames.back();
  if (frame.t <= last.t_cam) {
    return Status::Error("estimator AddFrame(): frame at " + Seconds(frame.t) + " is not after the newest state at " +
                         Seconds(last.t_cam) + "; ignored");
  }
  if (Status s = CheckFeatures(frame); !s.ok()) return Status::Error("estimator AddFrame(): " + s.message());
  const double t_imu = frame.t + td;
  if (t_imu <= last.t_imu()) {
    // Only when td dropped by more than the frame interval since the newest state was added.
    return Status::Error("estimator AddFrame(): frame at " + Seconds(frame.t) + " maps to IMU time " + Seconds(t_imu) +
                         ", not after the newest state's; ignored");
  }
  if (imu.empty() || imu.back().t < t_imu) {
    return Status::Error("estimator AddFrame(): IMU up to " + Seconds(t_imu) + " has not arrived (latest " +
                             (imu.empty() ? std::string("none") : Seconds(imu.back().t)) + "); retry later",
                         StatusCode::kUnavailable);
  }
  if (const double gap = imu.LongestGap(last.t_imu(), t_imu); gap > opts().max_bridged_imu_gap_s + kGapTolerance) {
    return Fail(EstimatorFailure::kImuGap,
                "no IMU for " + Seconds(gap) + " before the frame at " + Seconds(frame.t) +
                    " (bridged up to max_bridged_imu_gap_s = " + Seconds(opts().max_bridged_imu_gap_s) + ")");
  }
  StatusOr<ImuPreintegration> pre = ImuPreintegration::Create(imu.Slice(last.t_imu(), t_imu), last.t_imu(), t_imu,
                                                              sensors.imu_noise, last.bg(), last.ba(), GapNoise());
  if (!pre.ok()) return Status::Error("estimator AddFrame(): " + pre.status().message());

  auto state = std::make_unique<FrameState>();
  state->t_cam = frame.t;
  state->td_ref = td;
  state->preintegration = std::make_shared<ImuPreintegration>(std::move(pre).value());
  const NavState predicted = state->preintegration->Predict(last.nav_state(), last.bg(), last.ba(), GravityWorld());
  state->pose = ToPoseBlock(Pose(predicted.q_w_b, predicted.p_w_b));
  state->speed_bias << predicted.v_w_b, last.bg(), last.ba();
  state->gyro = GyroAt(imu, t_imu);
  state->num_features = static_cast<int>(frame.features.size());
  // The previous newest state before this solve, for the jump check.
  FrameState previous_before;
  previous_before.t_cam = last.t_cam;
  previous_before.pose = last.pose;
  previous_before.speed_bias = last.speed_bias;
  const FrameState* previous_newest = &last;
  frames.push_back(std::move(state));
  AddObservations(frame, frames.back().get());
  // In motion-only mode the keyframe decision comes before the solve and stands after it (outlier
  // removal may change the parallax it reads); otherwise it follows the solve.
  const bool window_full = static_cast<int>(frames.size()) > opts().window_size;
  std::optional<bool> keyframe_before;
  if (opts().motion_only_non_keyframes && window_full) keyframe_before = SecondNewestIsKeyframe();
  const bool motion_only = keyframe_before == false;
  MarginalizationStep marginalization;
  if (motion_only) {
    if (Status s = RunMarginalization(/*second_newest_is_keyframe=*/false, &marginalization); !s.ok()) return s;
  }
  TriangulateNew();
  ReintegrateIfNeeded();

  const std::vector<Landmark*> selected = SelectLandmarks();
  const SolveReport report = motion_only ? RefineNewest(selected) : Solve(selected);
  if (!report.usable) return Fail(EstimatorFailure::kSolverFailed, report.message);
  // The motion-only refinement leaves the previous newest state alone (it was marginalized).
  if (Status s = CheckSolvedState(previous_before, motion_only ? nullptr : previous_newest); !s.ok()) return s;
  const int outliers = motion_only ? 0 : RemoveOutliers(selected);

  const FrameState* newest = frames.back().get();
  int tracked = 0;
  for (const auto& [id, landmark] : landmarks) {
    if (landmark.triangulated && static_cast<int>(landmark.observations.size()) >= opts().min_observations &&
        landmark.observations.back().frame == newest) {
      ++tracked;
    }
  }
  weak_frames = tracked < opts().min_tracked_landmarks ? weak_frames + 1 : 0;
  if (weak_frames > opts().max_weak_frames) {
    return Fail(EstimatorFailure::kTooFewTracks, std::to_string(tracked) + " landmarks in the frame at " +
                                                     Seconds(frame.t) + " for " + std::to_string(weak_frames) +
                                                     " frames in a row");
  }

  EstimatorFrameOutput out = MakeOutput();
  out.num_landmarks = static_cast<int>(selected.size());
  out.num_outliers_removed = outliers;
  out.solver_iterations = report.iterations;
  out.solve_ms = report.solve_ms;
  out.solve_cpu_ms = report.solve_cpu_ms;
  out.pose_covariance = report.newest_pose_covariance;
  if (window_full && !motion_only) {
    const bool keyframe = keyframe_before ? *keyframe_before : SecondNewestIsKeyframe();
    if (Status s = RunMarginalization(keyframe, &marginalization); !s.ok()) return s;
  }
  out.marginalization = marginalization.kind;
  out.marginalization_ms = marginalization.ms;
  PropagateFromNewest(imu);
  out.total_ms = MsSince(start_time);
  return out;
}

Status SlidingWindowEstimator::Impl::RunMarginalization(bool second_newest_is_keyframe, MarginalizationStep* step) {
  const auto start = std::chrono::steady_clock::now();
  const Status s = second_newest_is_keyframe ? MarginalizeOldest() : MarginalizeSecondNewest();
  if (!s.ok()) return Fail(EstimatorFailure::kSolverFailed, "marginalization: " + s.message());
  step->kind = second_newest_is_keyframe ? MarginalizationKind::kOldest : MarginalizationKind::kSecondNewest;
  step->ms = MsSince(start);
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// Public API.

StatusOr<SlidingWindowEstimator> SlidingWindowEstimator::Create(const BackendOptions& options,
                                                                const EstimatorSensors& sensors) {
  if (Status s = options.Validate(); !s.ok()) return Status::Error("backend options: " + s.message());
  if (Status s = sensors.Validate(); !s.ok()) return s;
  estimator_internal::SensorModel model;
  model.focal_length_px = std::move(sensors.cameras[0].MakeModel()).value()->mean_focal_length_px();
  model.imu_noise = sensors.imu_noise;
  return SlidingWindowEstimator(std::make_unique<Impl>(options, model));
}

SlidingWindowEstimator::SlidingWindowEstimator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SlidingWindowEstimator::SlidingWindowEstimator(SlidingWindowEstimator&&) noexcept = default;
SlidingWindowEstimator& SlidingWindowEstimator::operator=(SlidingWindowEstimator&&) noexcept = default;
SlidingWindowEstimator::~SlidingWindowEstimator() = default;

Status SlidingWindowEstimator::Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& frames,
                                     const ImuBuffer& imu) {
  Status s = impl_->Start(estimate, frames, imu);
  if (!s.ok()) {
    // Leave nothing half-built behind.
    impl_->frames.clear();
    impl_->landmarks.clear();
    impl_->priors.clear();
  }
  return s;
}

StatusOr<EstimatorFrameOutput> SlidingWindowEstimator::AddFrame(const TrackedFrame& frame, const ImuBuffer& imu) {
  return impl_->AddFrame(frame, imu);
}

void SlidingWindowEstimator::Propagate(const ImuBuffer& imu) {
  if (impl_->status == EstimatorStatus::kTracking) impl_->Propagate(imu);
}

EstimatorStatus SlidingWindowEstimator::status() const { return impl_->status; }
EstimatorFailure SlidingWindowEstimator::failure() const { return impl_->failure; }
const std::string& SlidingWindowEstimator::failure_message() const { return impl_->failure_message; }
const std::optional<PropagatedState>& SlidingWindowEstimator::propagated() const { return impl_->propagated; }
double SlidingWindowEstimator::RequiredImuTime(int /*camera*/, double t_cam) const {
  return CameraToImuTime(t_cam, impl_->td);
}
void SlidingWindowEstimator::Reset() { impl_->Reset(); }

}  // namespace vio
