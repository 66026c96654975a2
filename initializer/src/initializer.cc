#include "vio/initializer/initializer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include <glog/logging.h>

#include "vio/core/covariance.h"
#include "vio/core/parallax.h"
#include "vio/core/preintegration.h"
#include "vio/core/so3.h"
#include "vio/core/time.h"
#include "vio/initializer/gyro_alignment.h"
#include "vio/initializer/image_motion.h"
#include "vio/initializer/inertial_alignment.h"
#include "vio/initializer/sfm.h"

namespace vio {
namespace {

// A static window must span at least this fraction of StaticStartOptions::window_s.
constexpr double kStaticWindowFill = 0.9;
// The image motion needs this many common features to call the images still: its noise floor
// falls with the count, and 40 coordinates keep the 8-parameter field well overdetermined.
constexpr int kStaticMinCommonFeatures = 20;

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Status CheckFrame(const TrackedFrame& frame, const std::optional<double>& last_t) {
  if (!std::isfinite(frame.t)) return Status::Error("frame: time is not finite");
  if (last_t && !(frame.t > *last_t)) {
    return Status::Error("frame at t = " + std::to_string(frame.t) + " s is not after the previous frame (" +
                         std::to_string(*last_t) + " s)");
  }
  for (const FeatureObservation& f : frame.features) {
    if (!f.normalized.allFinite()) {
      return Status::Error("frame at t = " + std::to_string(frame.t) + " s: feature " + std::to_string(f.id) +
                           ": normalized coordinates are not finite");
    }
  }
  return Status::Ok();
}

double MaxStd(const Eigen::Vector3d& sum, const Eigen::Vector3d& sq_sum, int n) {
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Vector3d var = (sq_sum / n - mean.cwiseProduct(mean)).cwiseMax(0.0);
  return std::sqrt(var.maxCoeff());
}

}  // namespace

Status InitializerSensors::Validate() const {
  if (Status s = ValidateCameras(cameras, 1, "sensors.cameras"); !s.ok()) return s;
  const Status noise = imu_noise.Validate();
  if (!noise.ok()) return Status::Error("sensors.imu_noise: " + noise.message());
  return Status::Ok();
}

std::string ToString(InitStatus status) {
  switch (status) {
    case InitStatus::kWaitingForData: return "waiting_for_data";
    case InitStatus::kStaticWaitingForMotion: return "static_waiting_for_motion";
    case InitStatus::kSucceeded: return "succeeded";
    case InitStatus::kFailed: return "failed";
  }
  return "waiting_for_data";
}

StatusOr<Initializer> Initializer::Create(const InitializerOptions& options, const InitializerSensors& sensors) {
  if (Status o = options.Validate(); !o.ok()) return o;
  if (Status s = sensors.Validate(); !s.ok()) return s;
  const CameraCalibration& camera = sensors.cameras[0];
  SensorModel model;
  model.focal_length_px = std::move(camera.MakeModel()).value()->mean_focal_length_px();
  model.imu_noise = sensors.imu_noise;
  model.T_b_c = camera.T_b_c;
  model.td = camera.td;
  return Initializer(options, model);
}

void Initializer::Reset() { *this = Initializer(options_, sensors_); }

Status Initializer::AddFrame(const TrackedFrame& frame, const ImuBuffer& imu) {
  if (Status check = CheckFrame(frame, last_frame_t_); !check.ok()) return check;
  last_frame_t_ = frame.t;
  if (done()) return Status::Ok();
  if (!first_frame_t_) first_frame_t_ = frame.t;
  if (!trying_since_t_) trying_since_t_ = frame.t;
  result_.data_time_s = frame.t - *first_frame_t_;

  if (UpdateStatic(frame, imu)) {
    trying_since_t_ = frame.t;
    // Nothing to learn from a still window but the priors: start the window at the latest frame.
    window_.assign(1, frame);
    previous_.reset();
    agreeing_attempts_ = 0;
    keyframes_before_attempt_ = 0;
    result_.status = InitStatus::kStaticWaitingForMotion;
    result_.reason = InitFailure::kNone;
    result_.message = "static: waiting for motion";
    result_.num_keyframes = 1;
    return Status::Ok();
  }
  if (result_.status == InitStatus::kStaticWaitingForMotion) {
    result_.status = InitStatus::kWaitingForData;
    result_.message = "motion started";
  }

  if (IsKeyframe(frame)) {
    window_.push_back(frame);
    if (static_cast<int>(window_.size()) > options_.keyframes.max_keyframes) window_.erase(window_.begin());
    result_.num_keyframes = static_cast<int>(window_.size());
    if (static_cast<int>(window_.size()) < options_.keyframes.min_keyframes) {
      result_.reason = InitFailure::kTooFewKeyframes;
      result_.message =
          std::to_string(window_.size()) + " of " + std::to_string(options_.keyframes.min_keyframes) + " keyframes";
    } else if (keyframes_before_attempt_ > 0) {
      --keyframes_before_attempt_;
    } else {
      Attempt(imu);
    }
  }
  const double trying_s = frame.t - *trying_since_t_;
  if (!done() && options_.convergence.max_data_time_s > 0.0 && trying_s > options_.convergence.max_data_time_s) {
    result_.status = InitStatus::kFailed;
    result_.message = "timed out after " + std::to_string(trying_s) +
                      " s of data since the first or the last static frame; last reason: " + ToString(result_.reason) +
                      (result_.message.empty() ? "" : " (" + result_.message + ")");
    result_.reason = InitFailure::kTimedOut;
  }
  return Status::Ok();
}

bool Initializer::UpdateStatic(const TrackedFrame& frame, const ImuBuffer& imu) {
  const StaticStartOptions& opt = options_.static_start;
  if (!opt.enabled) return false;
  recent_frames_.push_back(frame);
  while (recent_frames_.size() > 2 && recent_frames_[1].t <= frame.t - opt.window_s) recent_frames_.pop_front();
  const TrackedFrame& oldest = recent_frames_.front();
  if (frame.t - oldest.t < kStaticWindowFill * opt.window_s) return false;

  const ImageMotion motion = MeasureImageMotion(oldest, frame);
  if (!motion.valid || motion.num_common < kStaticMinCommonFeatures ||
      motion.motion_rms * sensors_.focal_length_px > opt.max_parallax_px) {
    return false;
  }
  // IMU variance over the same span (IMU and camera clocks differ by td, small against the window).
  Eigen::Vector3d g_sum = Eigen::Vector3d::Zero(), g_sq = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_sum = Eigen::Vector3d::Zero(), a_sq = Eigen::Vector3d::Zero();
  int n = 0;
  for (auto it =
           std::lower_bound(imu.begin(), imu.end(), oldest.t, [](const ImuSample&s, double t) { return s.t < t; });
       it != imu.end() && it->t <= frame.t; ++it) {
    g_sum += it->gyro;
    g_sq += it->gyro.cwiseProduct(it->gyro);
    a_sum += it->accel;
    a_sq += it->accel.cwiseProduct(it->accel);
    ++n;
  }
  if (n < 10 || MaxStd(g_sum, g_sq, n) > opt.max_gyro_std || MaxStd(a_sum, a_sq, n) > opt.max_accel_std) return false;

  // Accumulate the samples of this static period not counted yet.
  const bool new_period = result_.status != InitStatus::kStaticWaitingForMotion;
  if (new_period) {
    static_gyro_sum_.setZero();
    static_gyro_sq_sum_.setZero();
    static_accel_sum_.setZero();
    static_count_ = 0;
    static_begin_ = oldest.t;
    static_last_imu_t_ = oldest.t - 1e-9;
  }
  for (auto it = imu.After(static_last_imu_t_); it != imu.end() && it->t <= frame.t; ++it) {
    static_gyro_sum_ += it->gyro;
    static_gyro_sq_sum_ += it->gyro.cwiseProduct(it->gyro);
    static_accel_sum_ += it->accel;
    ++static_count_;
    static_last_imu_t_ = it->t;
  }
  if (static_count_ == 0) return true;
  StaticPrior prior;
  prior.num_samples = static_count_;
  prior.bg = static_gyro_sum_ / static_count_;
  const Eigen::Vector3d var = (static_gyro_sq_sum_ / static_count_ - prior.bg.cwiseProduct(prior.bg)).cwiseMax(0.0);
  prior.bg_sigma = (var / static_count_).cwiseSqrt();
  prior.gravity_direction_b = -(static_accel_sum_ / static_count_).normalized();
  prior.t_end = static_last_imu_t_;
  prior.duration_s = static_last_imu_t_ - static_begin_;
  result_.static_prior = prior;
  return true;
}

bool Initializer::IsKeyframe(const TrackedFrame& frame) const {
  if (window_.empty()) return true;
  const TrackedFrame& last = window_.back();
  const ParallaxResult parallax = ComputeParallax(last, frame);
  return parallax.num_common < options_.keyframes.min_tracked_features ||
         parallax.mean_normalized * sensors_.focal_length_px >= options_.keyframes.min_parallax_px ||
         frame.t - last.t >= options_.keyframes.max_interval_s;
}

void Initializer::BackOff(double sigma_over_gate) {
  keyframes_before_attempt_ = static_cast<int>(std::floor(options_.convergence.skipped_keyframes_per_sigma_doubling *
                                                          std::log2(std::max(sigma_over_gate, 1.0))));
}

bool Initializer::AgreesWith(const InitEstimate& a, const InitEstimate& b) const {
  const ConvergenceOptions& c = options_.convergence;
  if (so3::AngularDistance(a.T_b_c.q(), b.T_b_c.q()) * 180.0 / M_PI > c.max_rotation_change_deg) return false;
  if ((a.T_b_c.p() - b.T_b_c.p()).norm() > c.max_translation_change_m) return false;
  if (std::abs(a.td - b.td) > c.max_td_change_s) return false;
  // The SfM unit changes with the window, so compare a metric length both windows share.
  std::map<double, Eigen::Vector3d> positions_b;
  for (const KeyframeState& k : b.keyframes) positions_b[k.t_cam] = k.T_w_b.p();
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> common;
  for (const KeyframeState& k : a.keyframes) {
    const auto it = positions_b.find(k.t_cam);
    if (it != positions_b.end()) common.emplace_back(k.T_w_b.p(), it->second);
  }
  if (common.size() < 2) return false;
  const double length_a = (common.back().first - common.front().first).norm();
  const double length_b = (common.back().second - common.front().second).norm();
  if (length_b <= 0.0) return false;
  return std::abs(length_a / length_b - 1.0) <= c.max_scale_change_relative;
}

void Initializer::Attempt(const ImuBuffer& imu) {
  ++result_.attempts;
  StageTimes times;
  const Clock::time_point start = Clock::now();
  auto finish = [&](InitFailure reason, const std::string& message) {
    times.total_ms = MillisecondsSince(start);
    result_.last_attempt_times = times;
    result_.total_compute_ms += times.total_ms;
    result_.reason = reason;
    result_.message = message;
    VLOG(1) << "initializer attempt " << result_.attempts << " after " << result_.data_time_s << " s of data ("
            << window_.size() << " frames): " << ToString(reason) << ": " << message
            << (keyframes_before_attempt_ > 0
                    ? "; no attempt at the next " + std::to_string(keyframes_before_attempt_) + " keyframe(s)"
                    : "");
    if (reason != InitFailure::kNone && reason != InitFailure::kNotConverged) {
      previous_.reset();
      agreeing_attempts_ = 0;
    }
  };

  // Stage 0.
  Clock::time_point stage = Clock::now();
  const SfmResult sfm = RunSfm(window_, sensors_.focal_length_px, options_.sfm);
  times.sfm_ms = MillisecondsSince(stage);
  if (sfm.failure != InitFailure::kNone) return finish(sfm.failure, "SfM: " + sfm.message);

  // Stage 1.
  stage = Clock::now();
  const bool use_static = result_.static_prior.has_value() &&
                          window_.front().t - result_.static_prior->t_end < options_.static_start.prior_validity_s;
  GyroAlignmentGuess guess;
  guess.q_b_c = sensors_.T_b_c.q();
  guess.estimate_rotation = options_.extrinsic_mode != ExtrinsicMode::kKnown;
  guess.use_linear_rotation = options_.extrinsic_mode == ExtrinsicMode::kUnknown;
  guess.estimate_td = options_.td_mode == TimeOffsetMode::kEstimate;
  guess.td = sensors_.td;
  if (previous_ && guess.estimate_td) guess.td = previous_->td;  // converges in fewer compensations
  if (use_static) {
    guess.bg = result_.static_prior->bg;
    guess.bg_prior_sigma =
        std::hypot(result_.static_prior->bg_sigma.maxCoeff(), options_.static_start.gyro_bias_prior_sigma);
  }
  GyroAlignmentResult gyro = AlignGyroscope(sfm.keyframes, imu, sensors_.imu_noise, options_.gyro, guess);
  times.gyro_ms = MillisecondsSince(stage);
  if (gyro.failure != InitFailure::kNone) return finish(gyro.failure, "stage 1: " + gyro.message);

  // Joint visual-gyroscope adjustment, then stage 1 again on its poses (for the covariance and a
  // last compensation); a failed refinement keeps the vision-only poses.
  stage = Clock::now();
  std::vector<CameraKeyframe> all_keyframes = sfm.keyframes;
  std::map<FeatureId, Eigen::Vector3d> points_c0 = sfm.points_c0;
  if (options_.gyro.joint_refinement_iterations > 0) {
    const VisualGyroRefinement joint = RefineWithVisualGyroscope(window_, sfm, gyro, imu, sensors_.imu_noise,
                                                                 sensors_.focal_length_px, options_.gyro, guess);
    if (joint.usable) {
      GyroAlignmentGuess refined_guess = guess;
      refined_guess.q_b_c = joint.q_b_c;
      refined_guess.td = joint.td;
      refined_guess.bg = joint.bg;
      refined_guess.use_linear_rotation = false;
      GyroAlignmentResult refined =
          AlignGyroscope(joint.keyframes, imu, sensors_.imu_noise, options_.gyro, refined_guess);
      if (refined.failure == InitFailure::kNone) {
        gyro = std::move(refined);
        all_keyframes = joint.keyframes;
        points_c0 = joint.points_c0;
      }
    }
  }
  times.joint_ms = MillisecondsSince(stage);

  // Stage 2, on the keyframes stage 1 could use, preintegrated at the compensated stamps. Stage 1
  // checked the IMU coverage before its last sub-threshold increment: the newest keyframe may lack
  // IMU at the final time offset.
  stage = Clock::now();
  int first = gyro.first_keyframe;
  int last = gyro.first_keyframe + gyro.num_keyframes - 1;
  while (first <= last && !imu.Covers(CameraToImuTime(all_keyframes[first].t_cam, gyro.td))) ++first;
  while (last >= first && !imu.Covers(CameraToImuTime(all_keyframes[last].t_cam, gyro.td))) --last;
  if (last - first + 1 < 3) {
    return finish(InitFailure::kNotEnoughImu,
                  "IMU does not cover 3 keyframes at td = " + std::to_string(gyro.td) + " s");
  }
  const std::vector<CameraKeyframe> keyframes(all_keyframes.begin() + first, all_keyframes.begin() + last + 1);
  StatusOr<std::vector<ImuPreintegration>> pims =
      PreintegrateKeyframes(keyframes, imu, gyro.td, sensors_.imu_noise, gyro.bg, Eigen::Vector3d::Zero());
  if (!pims.ok()) return finish(InitFailure::kNotEnoughImu, pims.status().message());
  InertialAlignmentInput input;
  input.keyframes = &keyframes;
  input.preintegrations = &*pims;
  input.q_b_c = gyro.q_b_c;
  if (options_.extrinsic_mode == ExtrinsicMode::kKnown) input.known_p_b_c = sensors_.T_b_c.p();
  const Eigen::Matrix3d R_c0_b0 = keyframes.front().T_c0_c.R() * gyro.q_b_c.toRotationMatrix().transpose();
  if (use_static) {
    // Carry the static gravity direction from the end of the static period to the first keyframe.
    Eigen::Matrix3d R_b0_bs = Eigen::Matrix3d::Identity();
    const double t_b0 = CameraToImuTime(keyframes.front().t_cam, gyro.td);
    if (t_b0 > result_.static_prior->t_end + 1e-3) {
      StatusOr<ImuPreintegration> carry =
          ImuPreintegration::Create(imu.Slice(result_.static_prior->t_end, t_b0), result_.static_prior->t_end, t_b0,
                                    sensors_.imu_noise, gyro.bg, Eigen::Vector3d::Zero());
      if (carry.ok()) R_b0_bs = carry->delta_q().toRotationMatrix().transpose();
    }
    input.gravity_direction_prior_c0 = R_c0_b0 * R_b0_bs * result_.static_prior->gravity_direction_b;
    input.gravity_prior_sigma_rad = options_.static_start.gravity_prior_sigma_rad;
  }
  const InertialAlignmentResult s2 = SolveScaleGravityTranslation(input, options_.inertial);
  times.linear_ms = MillisecondsSince(stage);
  if (s2.failure != InitFailure::kNone) return finish(s2.failure, "stage 2: " + s2.message);

  // Stage 3 and the hand-off state.
  stage = Clock::now();
  const InertialAlignmentResult s3 = RefineScaleGravityTranslation(input, s2, options_.inertial);
  if (s3.failure != InitFailure::kNone) {
    times.refine_ms = MillisecondsSince(stage);
    return finish(s3.failure, "stage 3: " + s3.message);
  }
  const double p_sigma = LargestSigma(s3.p_b_c_covariance);
  const double scale_sigma = std::sqrt(std::max(0.0, s3.scale_variance)) / s3.scale;
  if (p_sigma > options_.inertial.max_translation_sigma_m || scale_sigma > options_.inertial.max_scale_relative_sigma) {
    times.refine_ms = MillisecondsSince(stage);
    BackOff(std::max(p_sigma / options_.inertial.max_translation_sigma_m,
                     scale_sigma / options_.inertial.max_scale_relative_sigma));
    return finish(InitFailure::kTranslationNotConverged,
                  "sigma p_b_c " + std::to_string(p_sigma) + " m, scale " + std::to_string(100.0 * scale_sigma) + " %");
  }
  const double gravity_sigma_deg = LargestSigma(s3.gravity_covariance) * 180.0 / M_PI;
  if (options_.inertial.max_gravity_sigma_deg > 0.0 && gravity_sigma_deg > options_.inertial.max_gravity_sigma_deg) {
    times.refine_ms = MillisecondsSince(stage);
    BackOff(gravity_sigma_deg / options_.inertial.max_gravity_sigma_deg);
    return finish(InitFailure::kGravityNotConverged, "sigma gravity " + std::to_string(gravity_sigma_deg) + " deg");
  }

  InitEstimate estimate;
  estimate.T_b_c = Pose(gyro.q_b_c, s3.p_b_c);
  estimate.td = gyro.td;
  estimate.bg = gyro.bg;
  estimate.ba = s3.ba;
  estimate.scale = s3.scale;
  estimate.g_c0 = s3.g_c0;
  estimate.q_w_c0 = GravityAlignedRotation(s3.g_c0, R_c0_b0);
  const std::vector<Eigen::Vector3d> velocities = RecoverVelocities(input, s3);
  const Eigen::Matrix3d R_c_b = gyro.q_b_c.toRotationMatrix().transpose();
  const Eigen::Vector3d p_c0_b0 = s3.scale * keyframes.front().T_c0_c.p() - R_c0_b0 * s3.p_b_c;
  for (size_t k = 0; k < keyframes.size(); ++k) {
    const Eigen::Matrix3d R_c0_b = keyframes[k].T_c0_c.R() * R_c_b;
    const Eigen::Vector3d p_c0_b = s3.scale * keyframes[k].T_c0_c.p() - R_c0_b * s3.p_b_c;
    KeyframeState state;
    state.t_cam = keyframes[k].t_cam;
    state.T_w_b = Pose(estimate.q_w_c0.toRotationMatrix() * R_c0_b, estimate.q_w_c0 * (p_c0_b - p_c0_b0));
    state.v_w_b = estimate.q_w_c0 * velocities[k];
    estimate.keyframes.push_back(state);
  }
  for (const auto& [id, p] : points_c0) estimate.points_w[id] = estimate.q_w_c0 * (s3.scale * p - p_c0_b0);
  estimate.R_b_c_covariance = gyro.covariance.topLeftCorner<3, 3>();
  estimate.td_variance = gyro.covariance(3, 3);
  estimate.bg_covariance = gyro.covariance.bottomRightCorner<3, 3>();
  estimate.p_b_c_covariance = s3.p_b_c_covariance;
  estimate.scale_relative_sigma = scale_sigma;
  estimate.gravity_covariance = s3.gravity_covariance;
  estimate.ba_covariance = s3.ba_covariance;
  estimate.rotation_excitation = gyro.linear.excitation;
  estimate.td_compensations = gyro.td_compensations;
  estimate.sfm_reprojection_rms_px = sfm.reprojection_rms_px;
  estimate.gravity_magnitude_stage2 = s2.gravity_magnitude_unconstrained;
  times.refine_ms = MillisecondsSince(stage);

  // Stability: successive accepted attempts must agree.
  agreeing_attempts_ = previous_ && AgreesWith(estimate, *previous_) ? agreeing_attempts_ + 1 : 1;
  previous_ = estimate;
  if (agreeing_attempts_ < options_.convergence.stable_attempts) {
    return finish(InitFailure::kNotConverged, std::to_string(agreeing_attempts_) + " of " +
                                                  std::to_string(options_.convergence.stable_attempts) +
                                                  " agreeing attempts");
  }
  finish(InitFailure::kNone, "initialized");
  result_.status = InitStatus::kSucceeded;
  result_.estimate = std::move(estimate);
}

}  // namespace vio
