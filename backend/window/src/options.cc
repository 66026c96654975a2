#include "vio/backend/options.h"

#include <cmath>

namespace vio {
namespace {

Status Positive(const char* name, double value) {
  if (std::isfinite(value) && value > 0.0) return Status::Ok();
  return Status::Error(std::string("estimator.") + name + " must be finite and > 0, got " + std::to_string(value));
}

Status NonNegative(const char* name, double value) {
  if (std::isfinite(value) && value >= 0.0) return Status::Ok();
  return Status::Error(std::string("estimator.") + name + " must be finite and >= 0, got " + std::to_string(value));
}

Status AtLeast(const char* name, int value, int minimum) {
  if (value >= minimum) return Status::Ok();
  return Status::Error(std::string("estimator.") + name + " must be >= " + std::to_string(minimum) + ", got " +
                       std::to_string(value));
}

}  // namespace

std::string ToString(ReprojectionModel model) {
  switch (model) {
    case ReprojectionModel::kImuInterpolation: return "imu_interpolation";
    case ReprojectionModel::kFeatureVelocity: return "feature_velocity";
  }
  return "unknown";
}

StatusOr<ReprojectionModel> ReprojectionModelFromString(const std::string& name) {
  if (name == "imu_interpolation") return ReprojectionModel::kImuInterpolation;
  if (name == "feature_velocity") return ReprojectionModel::kFeatureVelocity;
  return Status::Error("unknown reprojection model '" + name + "' (imu_interpolation | feature_velocity)");
}

std::string ToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
  }
  return "unknown";
}

StatusOr<RobustLoss> RobustLossFromString(const std::string& name) {
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  return Status::Error("unknown robust loss '" + name + "' (huber | cauchy)");
}

Status MarginalizationOptions::Validate() const {
  if (!(relative_eigenvalue_threshold > 0.0 && relative_eigenvalue_threshold < 1.0)) {
    return Status::Error("marginalization.relative_eigenvalue_threshold must be in (0, 1), got " +
                         std::to_string(relative_eigenvalue_threshold));
  }
  return Status::Ok();
}

Status EstimatorOptions::Validate() const {
  // The second-newest / third-newest keyframe test needs three states besides the oldest.
  for (const Status& s : {
           AtLeast("window_size", window_size, 3),
           Positive("keyframe_parallax_px", keyframe_parallax_px),
           AtLeast("keyframe_min_common_features", keyframe_min_common_features, 0),
           AtLeast("min_observations", min_observations, 2),
           Positive("min_triangulation_angle_deg", min_triangulation_angle_deg),
           Positive("min_depth_m", min_depth_m),
           Positive("max_depth_m", max_depth_m),
           Positive("pixel_sigma", pixel_sigma),
           Positive("loss_scale_px", loss_scale_px),
           Positive("outlier_threshold_px", outlier_threshold_px),
           AtLeast("max_num_iterations", max_num_iterations, 1),
           NonNegative("max_solver_time_s", max_solver_time_s),
           Positive("function_tolerance", function_tolerance),
           AtLeast("num_threads", num_threads, 1),
           Positive("reintegrate_gyro_bias_change", reintegrate_gyro_bias_change),
           Positive("reintegrate_accel_bias_change", reintegrate_accel_bias_change),
           AtLeast("min_tracked_landmarks", min_tracked_landmarks, 0),
           AtLeast("max_weak_frames", max_weak_frames, 0),
           Positive("max_gyro_bias", max_gyro_bias),
           Positive("max_accel_bias", max_accel_bias),
           Positive("max_position_jump_m", max_position_jump_m),
           Positive("max_rotation_jump_deg", max_rotation_jump_deg),
           Positive("max_velocity_jump_m_s", max_velocity_jump_m_s),
           Positive("max_imu_gap_s", max_imu_gap_s),
           Positive("max_bridged_imu_gap_s", max_bridged_imu_gap_s),
           Positive("imu_gap_gyro_noise_density", imu_gap_gyro_noise_density),
           Positive("imu_gap_accel_noise_density", imu_gap_accel_noise_density),
       }) {
    if (!s.ok()) return s;
  }
  if (min_observations > window_size + 1) {
    return Status::Error("estimator.min_observations must be <= window_size + 1, got " +
                         std::to_string(min_observations));
  }
  if (max_bridged_imu_gap_s < max_imu_gap_s) {
    return Status::Error("estimator.max_bridged_imu_gap_s must be >= max_imu_gap_s");
  }
  if (max_depth_m <= min_depth_m) return Status::Error("estimator.max_depth_m must be > min_depth_m");
  if (min_triangulation_angle_deg >= 90.0) return Status::Error("estimator.min_triangulation_angle_deg must be < 90");
  return Status::Ok();
}

Status BackendOptions::Validate() const {
  if (Status s = marginalization.Validate(); !s.ok()) return s;
  return estimator.Validate();
}

}  // namespace vio
