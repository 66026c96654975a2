#include "vio/initializer/options.h"

#include <cmath>
#include <string>

#include "vio/initializer/types.h"

namespace vio {
namespace {

Status Positive(const char* field, double value) {
  if (std::isfinite(value) && value > 0.0) return Status::Ok();
  return Status::Error(std::string(field) + " must be finite and > 0, got " + std::to_string(value));
}

Status NonNegative(const char* field, double value) {
  if (std::isfinite(value) && value >= 0.0) return Status::Ok();
  return Status::Error(std::string(field) + " must be finite and >= 0, got " + std::to_string(value));
}

Status AtLeast(const char* field, int value, int minimum) {
  if (value >= minimum) return Status::Ok();
  return Status::Error(std::string(field) + " must be >= " + std::to_string(minimum) + ", got " +
                       std::to_string(value));
}

Status InOpenUnit(const char* field, double value) {
  if (std::isfinite(value) && value > 0.0 && value < 1.0) return Status::Ok();
  return Status::Error(std::string(field) + " must be in (0, 1), got " + std::to_string(value));
}

// Returns the first error of a list of checks.
template <typename... Statuses>
Status First(const Statuses&... statuses) {
  for (const Status* s : {&statuses...}) {
    if (!s->ok()) return *s;
  }
  return Status::Ok();
}

Status Prefixed(const std::string& prefix, const Status& status) {
  return status.ok() ? status : Status::Error(prefix + "." + status.message());
}

}  // namespace

std::string ToString(ExtrinsicMode mode) {
  switch (mode) {
    case ExtrinsicMode::kKnown: return "known";
    case ExtrinsicMode::kInitialGuess: return "initial_guess";
    case ExtrinsicMode::kUnknown: return "unknown";
  }
  return "unknown";
}

StatusOr<ExtrinsicMode> ExtrinsicModeFromString(const std::string& name) {
  for (ExtrinsicMode mode : {ExtrinsicMode::kKnown, ExtrinsicMode::kInitialGuess, ExtrinsicMode::kUnknown}) {
    if (ToString(mode) == name) return mode;
  }
  return Status::Error("unknown extrinsic mode '" + name + "' (known, initial_guess, unknown)");
}

std::string ToString(TimeOffsetMode mode) { return mode == TimeOffsetMode::kFixed ? "fixed" : "estimate"; }

StatusOr<TimeOffsetMode> TimeOffsetModeFromString(const std::string& name) {
  if (name == "fixed") return TimeOffsetMode::kFixed;
  if (name == "estimate") return TimeOffsetMode::kEstimate;
  return Status::Error("unknown time-offset mode '" + name + "' (fixed, estimate)");
}

std::string ToString(InitFailure failure) {
  switch (failure) {
    case InitFailure::kNone: return "none";
    case InitFailure::kTooFewKeyframes: return "too_few_keyframes";
    case InitFailure::kNotEnoughParallax: return "not_enough_parallax";
    case InitFailure::kSfmFailed: return "sfm_failed";
    case InitFailure::kNotEnoughImu: return "not_enough_imu";
    case InitFailure::kNotEnoughRotation: return "not_enough_rotation";
    case InitFailure::kTimeOffsetNotConverged: return "time_offset_not_converged";
    case InitFailure::kTimeOffsetImplausible: return "time_offset_implausible";
    case InitFailure::kGyroBiasImplausible: return "gyro_bias_implausible";
    case InitFailure::kRotationAlignmentFailed: return "rotation_alignment_failed";
    case InitFailure::kScaleNotPositive: return "scale_not_positive";
    case InitFailure::kGravityMagnitudeImplausible: return "gravity_magnitude_implausible";
    case InitFailure::kAccelBiasImplausible: return "accel_bias_implausible";
    case InitFailure::kTranslationNotConverged: return "translation_not_converged";
    case InitFailure::kGravityNotConverged: return "gravity_not_converged";
    case InitFailure::kNotConverged: return "not_converged";
    case InitFailure::kTimedOut: return "timed_out";
  }
  return "none";
}

Status KeyframeOptions::Validate() const {
  Status s = First(Positive("min_parallax_px", min_parallax_px),
                   AtLeast("min_tracked_features", min_tracked_features, 0), Positive("max_interval_s", max_interval_s),
                   AtLeast("min_keyframes", min_keyframes, 5), AtLeast("max_keyframes", max_keyframes, 5));
  if (!s.ok()) return s;
  if (max_keyframes < min_keyframes) {
    return Status::Error("max_keyframes (" + std::to_string(max_keyframes) + ") must be >= min_keyframes (" +
                         std::to_string(min_keyframes) + ")");
  }
  return Status::Ok();
}

Status SfmOptions::Validate() const {
  return First(
      AtLeast("min_common_features", min_common_features, 8), Positive("min_pair_parallax_px", min_pair_parallax_px),
      Positive("ransac_threshold_px", ransac_threshold_px), InOpenUnit("ransac_confidence", ransac_confidence),
      Positive("min_triangulation_angle_deg", min_triangulation_angle_deg),
      Positive("max_reprojection_error_px", max_reprojection_error_px), AtLeast("min_pnp_inliers", min_pnp_inliers, 6),
      AtLeast("bundle_adjustment_iterations", bundle_adjustment_iterations, 0),
      AtLeast("max_tracks_per_keyframe", max_tracks_per_keyframe, 8));
}

Status GyroAlignmentOptions::Validate() const {
  return First(NonNegative("min_rotation_excitation", min_rotation_excitation),
               Positive("robust_threshold_deg", robust_threshold_deg),
               Positive("camera_rotation_sigma_rad", camera_rotation_sigma_rad),
               Positive("td_compensation_threshold_s", td_compensation_threshold_s),
               AtLeast("max_td_compensations", max_td_compensations, 0), Positive("max_abs_td_s", max_abs_td_s),
               Positive("max_gyro_bias_rad_s", max_gyro_bias_rad_s), Positive("huber_threshold", huber_threshold),
               AtLeast("max_iterations", max_iterations, 1),
               AtLeast("joint_refinement_iterations", joint_refinement_iterations, 0),
               Positive("min_feature_sigma_px", min_feature_sigma_px),
               Positive("joint_reprojection_loss_scale", joint_reprojection_loss_scale));
}

Status InertialAlignmentOptions::Validate() const {
  return First(
      Positive("gravity_magnitude", gravity_magnitude),
      Positive("max_gravity_magnitude_error", max_gravity_magnitude_error),
      Positive("huber_threshold", huber_threshold), AtLeast("reweighting_iterations", reweighting_iterations, 0),
      AtLeast("refinement_iterations", refinement_iterations, 1),
      Positive("max_translation_sigma_m", max_translation_sigma_m),
      Positive("max_scale_relative_sigma", max_scale_relative_sigma), Positive("max_accel_bias", max_accel_bias),
      NonNegative("camera_position_sigma_relative", camera_position_sigma_relative),
      NonNegative("accel_bias_prior_sigma", accel_bias_prior_sigma),
      NonNegative("max_gravity_sigma_deg", max_gravity_sigma_deg));
}

Status ConvergenceOptions::Validate() const {
  Status s = First(
      AtLeast("stable_attempts", stable_attempts, 1), Positive("max_rotation_change_deg", max_rotation_change_deg),
      Positive("max_translation_change_m", max_translation_change_m), Positive("max_td_change_s", max_td_change_s),
      Positive("max_scale_change_relative", max_scale_change_relative),
      NonNegative("skipped_keyframes_per_sigma_doubling", skipped_keyframes_per_sigma_doubling));
  if (!s.ok()) return s;
  if (!std::isfinite(max_data_time_s)) return Status::Error("max_data_time_s must be finite");
  return Status::Ok();
}

Status StaticStartOptions::Validate() const {
  return First(
      Positive("window_s", window_s), Positive("max_gyro_std", max_gyro_std), Positive("max_accel_std", max_accel_std),
      Positive("max_parallax_px", max_parallax_px), Positive("gyro_bias_prior_sigma", gyro_bias_prior_sigma),
      Positive("gravity_prior_sigma_rad", gravity_prior_sigma_rad), Positive("prior_validity_s", prior_validity_s));
}

Status InitializerOptions::Validate() const {
  return First(Prefixed("initializer.keyframes", keyframes.Validate()), Prefixed("initializer.sfm", sfm.Validate()),
               Prefixed("initializer.gyro", gyro.Validate()), Prefixed("initializer.inertial", inertial.Validate()),
               Prefixed("initializer.convergence", convergence.Validate()),
               Prefixed("initializer.static_start", static_start.Validate()));
}

}  // namespace vio
