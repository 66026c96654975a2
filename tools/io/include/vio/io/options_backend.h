#pragma once
// YAML mapping of vio::BackendOptions (configs/euroc_mono.yaml, key `backend:`). Nested structs are
// sub-mappings named like the fields; absent keys keep the defaults; unknown keys are errors.

#include <yaml-cpp/yaml.h>

#include "vio/backend/options.h"
#include "vio/core/status.h"
#include "vio/io/yaml_util.h"

namespace vio::io {

/// Reads the fields present in `reader` (the `backend` mapping) over *options, then validates.
/// Errors read "<file>:<line>: backend.<key>: <what>".
Status ReadBackendOptions(const YamlReader& reader, BackendOptions* options);

/// Every field as a mapping (the inverse of ReadBackendOptions).
YAML::Node BackendOptionsToYaml(const BackendOptions& options);

}  // namespace vio::io
