#pragma once
// The whole estimator's configuration file (configs/euroc_mono.yaml): the top-level `estimator:`
// choice (window | msckf) and one mapping per module, `frontend:`, `initializer:`, `backend:`
// (the sliding window's), `msckf:`, `imu:`, `recovery:` and `staging:`. Absent sections and keys
// keep the code defaults; unknown keys anywhere are errors naming file, line and key. The aggregate
// itself, vio::PipelineOptions, is library data (vio/backend/pipeline_options.h).

#include <string>

#include <yaml-cpp/yaml.h>

#include "vio/backend/pipeline_options.h"
#include "vio/core/status.h"
#include "vio/io/yaml_util.h"

namespace vio::io {

Status ReadPipelineOptions(const YamlReader& reader, PipelineOptions* options);
/// Reads a configuration file; an empty `path` gives the defaults.
StatusOr<PipelineOptions> LoadPipelineOptions(const std::string& path);
/// Every field of every section (the inverse of ReadPipelineOptions).
YAML::Node PipelineOptionsToYaml(const PipelineOptions& options);

}  // namespace vio::io
