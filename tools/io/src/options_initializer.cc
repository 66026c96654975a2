#include "vio/io/options_initializer.h"

#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace vio::io {
namespace {

using FieldPointer = std::variant<double*, int*, bool*>;
using Field = std::pair<const char*, FieldPointer>;

// The one table of keys per group: reading, writing and the known-key check all use it.
std::vector<std::pair<const char*, std::vector<Field>>> Groups(InitializerOptions& o) {
  return {
      {"keyframes",
       {{"min_parallax_px", &o.keyframes.min_parallax_px},
        {"min_tracked_features", &o.keyframes.min_tracked_features},
        {"max_interval_s", &o.keyframes.max_interval_s},
        {"max_keyframes", &o.keyframes.max_keyframes},
        {"min_keyframes", &o.keyframes.min_keyframes}}},
      {"sfm",
       {{"min_common_features", &o.sfm.min_common_features},
        {"min_pair_parallax_px", &o.sfm.min_pair_parallax_px},
        {"ransac_threshold_px", &o.sfm.ransac_threshold_px},
        {"ransac_confidence", &o.sfm.ransac_confidence},
        {"min_triangulation_angle_deg", &o.sfm.min_triangulation_angle_deg},
        {"max_reprojection_error_px", &o.sfm.max_reprojection_error_px},
        {"min_pnp_inliers", &o.sfm.min_pnp_inliers},
        {"bundle_adjustment_iterations", &o.sfm.bundle_adjustment_iterations},
        {"max_tracks_per_keyframe", &o.sfm.max_tracks_per_keyframe}}},
      {"gyro",
       {{"min_rotation_excitation", &o.gyro.min_rotation_excitation},
        {"robust_threshold_deg", &o.gyro.robust_threshold_deg},
        {"camera_rotation_sigma_rad", &o.gyro.camera_rotation_sigma_rad},
        {"td_compensation_threshold_s", &o.gyro.td_compensation_threshold_s},
        {"max_td_compensations", &o.gyro.max_td_compensations},
        {"max_abs_td_s", &o.gyro.max_abs_td_s},
        {"max_gyro_bias_rad_s", &o.gyro.max_gyro_bias_rad_s},
        {"huber_threshold", &o.gyro.huber_threshold},
        {"max_iterations", &o.gyro.max_iterations},
        {"joint_refinement_iterations", &o.gyro.joint_refinement_iterations},
        {"min_feature_sigma_px", &o.gyro.min_feature_sigma_px},
        {"joint_reprojection_loss_scale", &o.gyro.joint_reprojection_loss_scale}}},
      {"inertial",
       {{"gravity_magnitude", &o.inertial.gravity_magnitude},
        {"max_gravity_magnitude_error", &o.inertial.max_gravity_magnitude_error},
        {"huber_threshold", &o.inertial.huber_threshold},
        {"reweighting_iterations", &o.inertial.reweighting_iterations},
        {"refinement_iterations", &o.inertial.refinement_iterations},
        {"max_translation_sigma_m", &o.inertial.max_translation_sigma_m},
        {"max_scale_relative_sigma", &o.inertial.max_scale_relative_sigma},
        {"max_gravity_sigma_deg", &o.inertial.max_gravity_sigma_deg},
        {"max_accel_bias", &o.inertial.max_accel_bias},
        {"camera_position_sigma_relative", &o.inertial.camera_position_sigma_relative},
        {"accel_bias_prior_sigma", &o.inertial.accel_bias_prior_sigma}}},
      {"convergence",
       {{"stable_attempts", &o.convergence.stable_attempts},
        {"max_rotation_change_deg", &o.convergence.max_rotation_change_deg},
        {"max_translation_change_m", &o.convergence.max_translation_change_m},
        {"max_td_change_s", &o.convergence.max_td_change_s},
        {"max_scale_change_relative", &o.convergence.max_scale_change_relative},
        {"max_data_time_s", &o.convergence.max_data_time_s},
        {"skipped_keyframes_per_sigma_doubling", &o.convergence.skipped_keyframes_per_sigma_doubling}}},
      {"static_start",
       {{"enabled", &o.static_start.enabled},
        {"window_s", &o.static_start.window_s},
        {"max_gyro_std", &o.static_start.max_gyro_std},
        {"max_accel_std", &o.static_start.max_accel_std},
        {"max_parallax_px", &o.static_start.max_parallax_px},
        {"gyro_bias_prior_sigma", &o.static_start.gyro_bias_prior_sigma},
        {"gravity_prior_sigma_rad", &o.static_start.gravity_prior_sigma_rad},
        {"prior_validity_s", &o.static_start.prior_validity_s}}},
  };
}

Status ReadGroup(const YamlReader& reader, const std::vector<Field>& fields) {
  std::vector<std::string> known;
  known.reserve(fields.size());
  for (const Field& f : fields) known.emplace_back(f.first);
  if (Status keys = reader.CheckKnownKeys(known); !keys.ok()) return keys;
  for (const Field& f : fields) {
    Status s = std::visit([&](auto* value) { return reader.Get(f.first, value); }, f.second);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace

Status ReadInitializerOptions(const YamlReader& reader, InitializerOptions* options) {
  std::vector<std::string> known = {"extrinsic_mode", "td_mode"};
  for (const auto& [group, fields] : Groups(*options)) known.emplace_back(group);
  if (Status keys = reader.CheckKnownKeys(known); !keys.ok()) return keys;
  if (reader.Has("extrinsic_mode")) {
    std::string name;
    if (Status s = reader.Get("extrinsic_mode", &name); !s.ok()) return s;
    const StatusOr<ExtrinsicMode> mode = ExtrinsicModeFromString(name);
    if (!mode.ok()) return reader.Error("extrinsic_mode", mode.status().message());
    options->extrinsic_mode = *mode;
  }
  if (reader.Has("td_mode")) {
    std::string name;
    if (Status s = reader.Get("td_mode", &name); !s.ok()) return s;
    const StatusOr<TimeOffsetMode> mode = TimeOffsetModeFromString(name);
    if (!mode.ok()) return reader.Error("td_mode", mode.status().message());
    options->td_mode = *mode;
  }
  for (const auto& [group, fields] : Groups(*options)) {
    if (Status s = ReadGroup(reader.Child(group), fields); !s.ok()) return s;
  }
  const Status valid = options->Validate();
  if (!valid.ok()) return Status::Error(reader.source() + ": " + valid.message());
  return Status::Ok();
}

YAML::Node InitializerOptionsToYaml(const InitializerOptions& options) {
  InitializerOptions copy = options;
  YAML::Node node;
  node["extrinsic_mode"] = ToString(options.extrinsic_mode);
  node["td_mode"] = ToString(options.td_mode);
  for (const auto& [group, fields] : Groups(copy)) {
    YAML::Node sub;
    for (const Field& f : fields) {
      std::visit([&](auto* value) { sub[f.first] = *value; }, f.second);
    }
    node[group] = sub;
  }
  return node;
}

}  // namespace vio::io
