#include "vio/io/options_pipeline.h"

#include <string>
#include <vector>

#include "vio/io/options_backend.h"
#include "vio/io/options_frontend.h"
#include "vio/io/options_initializer.h"

namespace vio::io {
namespace {

constexpr const char* kEstimator = "estimator";
constexpr const char* kFrontend = "frontend";
constexpr const char* kInitializer = "initializer";
constexpr const char* kBackend = "backend";
constexpr const char* kImu = "imu";

// One table drives reading and writing of the imu: section.
template <typename Visitor>
void VisitFields(ImuNoiseScale* o, Visitor&& visit) {
  visit("gyro_noise_density_scale", &o->gyro_noise_density);
  visit("gyro_random_walk_scale", &o->gyro_random_walk);
  visit("accel_noise_density_scale", &o->accel_noise_density);
  visit("accel_random_walk_scale", &o->accel_random_walk);
}

Status ReadImuNoiseScale(const YamlReader& reader, ImuNoiseScale* options) {
  ImuNoiseScale result = *options;
  std::vector<std::string> known;
  Status status = Status::Ok();
  VisitFields(&result, [&](const char* key, double* field) {
    known.push_back(key);
    if (status.ok()) status = reader.Get(key, field);
  });
  if (!status.ok()) return status;
  if (Status s = reader.CheckKnownKeys(known); !s.ok()) return s;
  if (Status s = result.Validate(); !s.ok()) return Status::Error(reader.source() + ": " + kImu + ": " + s.message());
  *options = result;
  return Status::Ok();
}

}  // namespace

Status ReadPipelineOptions(const YamlReader& reader, PipelineOptions* options) {
  if (Status s = reader.CheckKnownKeys({kEstimator, kFrontend, kInitializer, kBackend, kImu}); !s.ok()) return s;
  if (Status s = ReadEnum(reader, kEstimator, EstimatorKindFromString, &options->estimator); !s.ok()) return s;
  if (Status s = ReadFrontendOptions(reader.Child(kFrontend), &options->frontend); !s.ok()) return s;
  if (Status s = ReadInitializerOptions(reader.Child(kInitializer), &options->initializer); !s.ok()) return s;
  if (Status s = ReadBackendOptions(reader.Child(kBackend), &options->backend); !s.ok()) return s;
  return ReadImuNoiseScale(reader.Child(kImu), &options->imu_noise_scale);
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
  ImuNoiseScale scale = options.imu_noise_scale;
  YAML::Node imu(YAML::NodeType::Map);
  VisitFields(&scale, [&](const char* key, double* field) { imu[key] = *field; });
  node[kImu] = imu;
  return node;
}

}  // namespace vio::io
