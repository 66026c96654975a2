#include "vio/io/options_pipeline.h"

#include <string>

#include "options_table.h"
#include "vio/io/options_backend.h"
#include "vio/io/options_frontend.h"
#include "vio/io/options_initializer.h"
#include "vio/io/options_msckf.h"

namespace vio::io {
namespace {

constexpr const char* kEstimator = "estimator";
constexpr const char* kFrontend = "frontend";
constexpr const char* kInitializer = "initializer";
constexpr const char* kBackend = "backend";
constexpr const char* kMsckf = "msckf";
constexpr const char* kImu = "imu";
constexpr const char* kRecovery = "recovery";
constexpr const char* kStaging = "staging";

// One table drives reading and writing of the imu: section.
template <typename Visitor>
void VisitFields(ImuNoiseScale* o, Visitor&& visit) {
  visit("gyro_noise_density_scale", &o->gyro_noise_density);
  visit("gyro_random_walk_scale", &o->gyro_random_walk);
  visit("accel_noise_density_scale", &o->accel_noise_density);
  visit("accel_random_walk_scale", &o->accel_random_walk);
}
template <typename Visitor>
void VisitFields(ImuRange* o, Visitor&& visit) {
  visit("gyro_range_rad_s", &o->gyro_rad_s);
  visit("accel_range_m_s2", &o->accel_m_s2);
}
template <typename Visitor>
void VisitFields(RecoveryOptions* o, Visitor&& visit) {
  visit("continue_world_frame", &o->continue_world_frame);
  visit("max_carry_s", &o->max_carry_s);
}
template <typename Visitor>
void VisitFields(StagingOptions* o, Visitor&& visit) {
  visit("frontend_prediction_lag", &o->frontend_prediction_lag);
}

/// The tables of this file, for options_table.h.
constexpr auto kVisitFields = [](auto* o, auto&& visit) { VisitFields(o, visit); };

}  // namespace

Status ReadPipelineOptions(const YamlReader& reader, PipelineOptions* options) {
  if (Status s =
          reader.CheckKnownKeys({kEstimator, kFrontend, kInitializer, kBackend, kMsckf, kImu, kRecovery, kStaging});
      !s.ok())
    return s;
  if (Status s = ReadEnum(reader, kEstimator, EstimatorKindFromString, &options->estimator); !s.ok()) return s;
  if (Status s = ReadFrontendOptions(reader.Child(kFrontend), &options->frontend); !s.ok()) return s;
  if (Status s = ReadInitializerOptions(reader.Child(kInitializer), &options->initializer); !s.ok()) return s;
  if (Status s = ReadBackendOptions(reader.Child(kBackend), &options->backend); !s.ok()) return s;
  if (Status s = ReadMsckfOptions(reader.Child(kMsckf), &options->msckf); !s.ok()) return s;
  if (Status s = ReadFieldTable(reader.Child(kImu), kVisitFields, &options->imu_noise_scale, &options->imu_range);
      !s.ok()) {
    return s;
  }
  if (Status s = ReadFieldTable(reader.Child(kRecovery), kVisitFields, &options->recovery); !s.ok()) return s;
  return ReadFieldTable(reader.Child(kStaging), kVisitFields, &options->staging);
}

StatusOr<PipelineOptions> LoadPipelineOptions(const std::string& path) {
  PipelineOptions options;
  if (path.empty()) return options;
  StatusOr<YAML::Node> node = LoadYamlFile(path);
  if (!node.ok()) return node.status();
  if (Status s = ReadPipelineOptions(YamlReader(*node, path), &options); !s.ok()) return s;
  return options;
}

YAML::Node PipelineOptionsToYaml(const PipelineOptions& options) {
  YAML::Node node;
  node[kEstimator] = ToString(options.estimator);
  node[kFrontend] = FrontendOptionsToYaml(options.frontend);
  node[kInitializer] = InitializerOptionsToYaml(options.initializer);
  node[kBackend] = BackendOptionsToYaml(options.backend);
  node[kMsckf] = MsckfOptionsToYaml(options.msckf);
  node[kImu] = FieldTableToYaml(kVisitFields, options.imu_noise_scale, options.imu_range);
  node[kRecovery] = FieldTableToYaml(kVisitFields, options.recovery);
  node[kStaging] = FieldTableToYaml(kVisitFields, options.staging);
  return node;
}

}  // namespace vio::io
