#pragma once
// Scenario files (YAML). configs/sim/*.yaml document every key with its default; absent keys keep
// the defaults of the structs in simulator.h, unknown keys are errors.
//
// Relative paths inside a scenario (trajectory.groundtruth.path) are resolved against the folder of
// the scenario file, never against the working directory.

#include <string>

#include "vio/core/status.h"
#include "vio/io/yaml_util.h"
#include "vio/sim/simulator.h"

namespace vio::sim {

StatusOr<Scenario> LoadScenario(const std::string& path);
/// `base_dir` resolves relative paths.
StatusOr<Scenario> ParseScenario(const vio::io::YamlReader& reader, const std::string& base_dir);

}  // namespace vio::sim
