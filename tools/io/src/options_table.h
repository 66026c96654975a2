#pragma once
// Reading and writing a flat options struct through its one field table (a `visit_fields(options,
// visitor)` callable calling visitor(key, &field) per field), so that reading and writing cannot
// drift apart: shared by the options_*.cc mappings of flat sections.

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "vio/core/status.h"
#include "vio/io/yaml_util.h"

namespace vio::io {

/// Reads the fields present in `reader` over *options, rejects unknown keys, then validates; the
/// error names file, key path and field.
template <typename Options, typename VisitFieldsFn>
Status ReadFieldTable(const YamlReader& reader, VisitFieldsFn visit_fields, Options* options) {
  Options result = *options;
  std::vector<std::string> known;
  Status status = Status::Ok();
  visit_fields(&result, [&](const char* key, auto* field) {
    known.push_back(key);
    if (status.ok()) status = reader.Get(key, field);
  });
  if (!status.ok()) return status;
  if (Status s = reader.CheckKnownKeys(known); !s.ok()) return s;
  if (Status s = result.Validate(); !s.ok()) {
    return Status::Error(reader.source() + ": " + reader.key_path() + ": " + s.message());
  }
  *options = result;
  return Status::Ok();
}

/// Every field of the table as a mapping.
template <typename Options, typename VisitFieldsFn>
YAML::Node FieldTableToYaml(const Options& options, VisitFieldsFn visit_fields) {
  Options copy = options;
  YAML::Node node(YAML::NodeType::Map);
  visit_fields(&copy, [&](const char* key, auto* field) { node[key] = *field; });
  return node;
}

}  // namespace vio::io
