#pragma once
// YAML mapping of vio::MsckfOptions (configs/euroc_mono.yaml, key `msckf:`): one flat mapping named
// like the fields; absent keys keep the defaults; unknown keys are errors.

#include <yaml-cpp/yaml.h>

#include "vio/core/status.h"
#include "vio/io/yaml_util.h"
#include "vio/msckf/options.h"

namespace vio::io {

/// Reads the fields present in `reader` (the `msckf` mapping) over *options, then validates.
/// Errors read "<file>:<line>: msckf.<key>: <what>".
Status ReadMsckfOptions(const YamlReader& reader, MsckfOptions* options);

/// Every field as a mapping (the inverse of ReadMsckfOptions).
YAML::Node MsckfOptionsToYaml(const MsckfOptions& options);

}  // namespace vio::io
