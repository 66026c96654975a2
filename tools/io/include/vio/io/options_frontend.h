#pragma once
// YAML mapping of vio::FrontendOptions (configs/euroc_mono.yaml, key `frontend:`). Keys are the field
// names of the struct; absent keys keep the defaults; unknown keys are errors.

#include <yaml-cpp/yaml.h>

#include "vio/core/status.h"
#include "vio/frontend/options.h"
#include "vio/io/yaml_util.h"

namespace vio::io {

/// Reads the fields present in `reader` (the `frontend` mapping) over *options, then validates.
/// Errors read "<file>:<line>: frontend.<key>: <what>".
Status ReadFrontendOptions(const YamlReader& reader, FrontendOptions* options);

/// Every field as a mapping (the inverse of ReadFrontendOptions).
YAML::Node FrontendOptionsToYaml(const FrontendOptions& options);

}  // namespace vio::io
