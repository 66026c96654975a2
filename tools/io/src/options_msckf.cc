#include "vio/io/options_msckf.h"

#include "options_table.h"

namespace vio::io {
namespace {

// One table drives reading and writing so the two cannot drift apart.
template <typename Visitor>
void VisitFields(MsckfOptions* o, Visitor&& visit) {
  visit("max_clones", &o->max_clones);
  visit("estimate_extrinsic", &o->estimate_extrinsic);
  visit("estimate_td", &o->estimate_td);
  visit("estimate_intrinsics", &o->estimate_intrinsics);
  visit("pixel_sigma", &o->pixel_sigma);
  visit("min_track_observations", &o->min_track_observations);
  visit("chi2_probability", &o->chi2_probability);
  visit("max_features_per_update", &o->max_features_per_update);
  visit("triangulation_max_iterations", &o->triangulation_max_iterations);
  visit("min_triangulation_angle_deg", &o->min_triangulation_angle_deg);
  visit("min_depth_m", &o->min_depth_m);
  visit("max_depth_m", &o->max_depth_m);
  visit("max_triangulation_error_px", &o->max_triangulation_error_px);
  visit("first_estimate_jacobians", &o->first_estimate_jacobians);
  visit("initial_tilt_sigma_deg", &o->initial_tilt_sigma_deg);
  visit("initial_yaw_sigma_deg", &o->initial_yaw_sigma_deg);
  visit("initial_position_sigma_m", &o->initial_position_sigma_m);
  visit("initial_velocity_sigma_m_s", &o->initial_velocity_sigma_m_s);
  visit("initial_gyro_bias_sigma", &o->initial_gyro_bias_sigma);
  visit("initial_accel_bias_sigma", &o->initial_accel_bias_sigma);
  visit("extrinsic_rotation_sigma_deg", &o->extrinsic_rotation_sigma_deg);
  visit("extrinsic_translation_sigma_m", &o->extrinsic_translation_sigma_m);
  visit("td_sigma_s", &o->td_sigma_s);
  visit("focal_sigma_px", &o->focal_sigma_px);
  visit("principal_point_sigma_px", &o->principal_point_sigma_px);
  visit("distortion_sigma", &o->distortion_sigma);
  visit("zupt_enabled", &o->zupt_enabled);
  visit("zupt_max_disparity_px", &o->zupt_max_disparity_px);
  visit("zupt_min_features", &o->zupt_min_features);
  visit("zupt_chi2_probability", &o->zupt_chi2_probability);
  visit("zupt_velocity_sigma_m_s", &o->zupt_velocity_sigma_m_s);
  visit("zupt_imu_noise_scale", &o->zupt_imu_noise_scale);
  visit("max_frames_without_update", &o->max_frames_without_update);
  visit("max_gyro_bias", &o->max_gyro_bias);
  visit("max_accel_bias", &o->max_accel_bias);
  visit("max_imu_gap_s", &o->max_imu_gap_s);
}

}  // namespace

Status ReadMsckfOptions(const YamlReader& reader, MsckfOptions* options) {
  return ReadFieldTable(
      reader, [](auto* o, auto&& visit) { VisitFields(o, visit); }, options);
}

YAML::Node MsckfOptionsToYaml(const MsckfOptions& options) {
  return FieldTableToYaml([](auto* o, auto&& visit) { VisitFields(o, visit); }, options);
}

}  // namespace vio::io
