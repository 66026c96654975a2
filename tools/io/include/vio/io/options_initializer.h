#pragma once
// YAML mapping of vio::InitializerOptions (configs/euroc_mono.yaml, key `initializer:`). Keys are
// the field names of the structs, grouped as in the struct (keyframes, sfm, gyro, inertial,
// convergence, static_start); enums are strings; absent keys keep the defaults; unknown keys are
// errors.

#include <yaml-cpp/yaml.h>

#include "vio/core/status.h"
#include "vio/initializer/options.h"
#include "vio/io/yaml_util.h"

namespace vio::io {

/// Reads the fields present in `reader` (the `initializer` mapping) over *options, then validates.
/// Errors read "<file>:<line>: initializer.<group>.<key>: <what>".
Status ReadInitializerOptions(const YamlReader& reader, InitializerOptions* options);

/// Every field as a mapping (the inverse of ReadInitializerOptions).
YAML::Node InitializerOptionsToYaml(const InitializerOptions& options);

}  // namespace vio::io
