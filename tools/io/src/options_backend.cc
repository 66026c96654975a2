#include "vio/io/options_backend.h"

#include <string>
#include <vector>

namespace vio::io {
namespace {

// One table per struct drives reading and writing so the two cannot drift apart.
template <typename Visitor>
void VisitFields(MarginalizationOptions* o, Visitor&& visit) {
  visit("relative_eigenvalue_threshold", &o->relative_eigenvalue_threshold);
}

template <typename Visitor>
void VisitFields(EstimatorOptions* o, Visitor&& visit) {
  visit("window_size", &o->window_size);
  visit("keyframe_parallax_px", &o->keyframe_parallax_px);
  visit("keyframe_min_common_features", &o->keyframe_min_common_features);
  visit("motion_only_non_keyframes", &o->motion_only_non_keyframes);
  visit("estimate_extrinsic", &o->estimate_extrinsic);
  visit("estimate_td", &o->estimate_td);
  visit("calibration_prior_from_initializer", &o->calibration_prior_from_initializer);
  visit("min_observations", &o->min_observations);
  visit("min_triangulation_angle_deg", &o->min_triangulation_angle_deg);
  visit("min_depth_m", &o->min_depth_m);
  visit("max_depth_m", &o->max_depth_m);
  visit("max_landmarks", &o->max_landmarks);
  visit("pixel_sigma", &o->pixel_sigma);
  visit("loss_scale_px", &o->loss_scale_px);
  visit("outlier_threshold_px", &o->outlier_threshold_px);
  visit("max_num_iterations", &o->max_num_iterations);
  visit("max_solver_time_s", &o->max_solver_time_s);
  visit("function_tolerance", &o->function_tolerance);
  visit("num_threads", &o->num_threads);
  visit("pose_covariance", &o->pose_covariance);
  visit("reintegrate_gyro_bias_change", &o->reintegrate_gyro_bias_change);
  visit("reintegrate_accel_bias_change", &o->reintegrate_accel_bias_change);
  visit("min_tracked_landmarks", &o->min_tracked_landmarks);
  visit("max_weak_frames", &o->max_weak_frames);
  visit("max_gyro_bias", &o->max_gyro_bias);
  visit("max_accel_bias", &o->max_accel_bias);
  visit("max_position_jump_m", &o->max_position_jump_m);
  visit("max_rotation_jump_deg", &o->max_rotation_jump_deg);
  visit("max_velocity_jump_m_s", &o->max_velocity_jump_m_s);
  visit("max_imu_gap_s", &o->max_imu_gap_s);
  visit("max_bridged_imu_gap_s", &o->max_bridged_imu_gap_s);
  visit("imu_gap_gyro_noise_density", &o->imu_gap_gyro_noise_density);
  visit("imu_gap_accel_noise_density", &o->imu_gap_accel_noise_density);
}

// Enum fields are written as strings.
constexpr const char* kReprojectionModel = "reprojection_model";
constexpr const char* kRobustLoss = "robust_loss";

template <typename Options>
Status ReadFields(const YamlReader& reader, Options* options, std::vector<std::string> known) {
  Status status = Status::Ok();
  VisitFields(options, [&](const char* key, auto* field) {
    known.emplace_back(key);
    if (status.ok()) status = reader.Get(key, field);
  });
  if (!status.ok()) return status;
  return reader.CheckKnownKeys(known);
}

template <typename Options>
YAML::Node FieldsToYaml(const Options& options) {
  Options copy = options;
  YAML::Node node(YAML::NodeType::Map);
  VisitFields(&copy, [&](const char* key, auto* field) { node[key] = *field; });
  return node;
}

Status ReadEstimator(const YamlReader& reader, EstimatorOptions* o) {
  if (Status s = ReadFields(reader, o, {kReprojectionModel, kRobustLoss}); !s.ok()) return s;
  if (Status s = ReadEnum(reader, kReprojectionModel, ReprojectionModelFromString, &o->reprojection_model); !s.ok()) {
    return s;
  }
  return ReadEnum(reader, kRobustLoss, RobustLossFromString, &o->robust_loss);
}

YAML::Node EstimatorToYaml(const EstimatorOptions& o) {
  YAML::Node node = FieldsToYaml(o);
  node[kReprojectionModel] = ToString(o.reprojection_model);
  node[kRobustLoss] = ToString(o.robust_loss);
  return node;
}

constexpr const char* kMarginalization = "marginalization";
constexpr const char* kEstimator = "estimator";

}  // namespace

Status ReadBackendOptions(const YamlReader& reader, BackendOptions* options) {
  BackendOptions result = *options;
  if (Status s = reader.CheckKnownKeys({kMarginalization, kEstimator}); !s.ok()) return s;
  if (Status s = ReadFields(reader.Child(kMarginalization), &result.marginalization, {}); !s.ok()) return s;
  if (Status s = ReadEstimator(reader.Child(kEstimator), &result.estimator); !s.ok()) return s;
  if (Status s = result.Validate(); !s.ok()) {
    return Status::Error(reader.source() + ": " + reader.key_path() + ": " + s.message());
  }
  *options = result;
  return Status::Ok();
}

YAML::Node BackendOptionsToYaml(const BackendOptions& options) {
  YAML::Node node(YAML::NodeType::Map);
  node[kMarginalization] = FieldsToYaml(options.marginalization);
  node[kEstimator] = EstimatorToYaml(options.estimator);
  return node;
}

}  // namespace vio::io
