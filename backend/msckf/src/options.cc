#include "vio/msckf/options.h"

#include <cmath>
#include <string>

namespace vio {
namespace {

Status Positive(const char* name, double value) {
  if (std::isfinite(value) && value > 0.0) return Status::Ok();
  return Status::Error(std::string("msckf.") + name + " must be finite and > 0, got " + std::to_string(value));
}

Status AtLeast(const char* name, int value, int minimum) {
  if (value >= minimum) return Status::Ok();
  return Status::Error(std::string("msckf.") + name + " must be >= " + std::to_string(minimum) + ", got " +
                       std::to_string(value));
}

}  // namespace

Status MsckfOptions::Validate() const {
  for (const Status& s : {
           AtLeast("max_clones", max_clones, 2),
           Positive("pixel_sigma", pixel_sigma),
           AtLeast("min_track_observations", min_track_observations, 2),
           AtLeast("triangulation_max_iterations", triangulation_max_iterations, 0),
           Positive("min_triangulation_angle_deg", min_triangulation_angle_deg),
           Positive("min_depth_m", min_depth_m),
           Positive("max_depth_m", max_depth_m),
           Positive("max_triangulation_error_px", max_triangulation_error_px),
           Positive("initial_tilt_sigma_deg", initial_tilt_sigma_deg),
           Positive("initial_yaw_sigma_deg", initial_yaw_sigma_deg),
           Positive("initial_position_sigma_m", initial_position_sigma_m),
           Positive("initial_velocity_sigma_m_s", initial_velocity_sigma_m_s),
           Positive("initial_gyro_bias_sigma", initial_gyro_bias_sigma),
           Positive("initial_accel_bias_sigma", initial_accel_bias_sigma),
           Positive("extrinsic_rotation_sigma_deg", extrinsic_rotation_sigma_deg),
           Positive("extrinsic_translation_sigma_m", extrinsic_translation_sigma_m),
           Positive("td_sigma_s", td_sigma_s),
           Positive("focal_sigma_px", focal_sigma_px),
           Positive("principal_point_sigma_px", principal_point_sigma_px),
           Positive("distortion_sigma", distortion_sigma),
           Positive("zupt_max_disparity_px", zupt_max_disparity_px),
           AtLeast("zupt_min_features", zupt_min_features, 1),
           Positive("zupt_velocity_sigma_m_s", zupt_velocity_sigma_m_s),
           Positive("zupt_imu_noise_scale", zupt_imu_noise_scale),
           AtLeast("max_frames_without_update", max_frames_without_update, 1),
           Positive("max_gyro_bias", max_gyro_bias),
           Positive("max_accel_bias", max_accel_bias),
           Positive("max_imu_gap_s", max_imu_gap_s),
       }) {
    if (!s.ok()) return s;
  }
  if (!(chi2_probability > 0.0 && chi2_probability < 1.0)) {
    return Status::Error("msckf.chi2_probability must be in (0, 1), got " + std::to_string(chi2_probability));
  }
  if (!(zupt_chi2_probability > 0.0 && zupt_chi2_probability < 1.0)) {
    return Status::Error("msckf.zupt_chi2_probability must be in (0, 1), got " + std::to_string(zupt_chi2_probability));
  }
  if (min_track_observations > max_clones) {
    return Status::Error("msckf.min_track_observations must be <= max_clones, got " +
                         std::to_string(min_track_observations));
  }
  if (max_depth_m <= min_depth_m) return Status::Error("msckf.max_depth_m must be > min_depth_m");
  if (min_triangulation_angle_deg >= 90.0) return Status::Error("msckf.min_triangulation_angle_deg must be < 90");
  return Status::Ok();
}

}  // namespace vio
