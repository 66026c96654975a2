#pragma once
// Reading and writing a flat options struct through its one field table (a `visit_fields(options,
// visitor)` callable calling visitor(key, &field) per field), so that reading and writing cannot
// drift apart: shared by the options_*.cc mappings of flat sections.

#include <string>
#include <tuple>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "vio/core/status.h"
#include "vio/io/yaml_util.h"

namespace vio::io {

/// Reads the fields present in `reader` over each of *options (one mapping may hold the fields of
/// several structs, each with its table), rejects unknown keys, then validates each; the error
/// names file, key path and field. Nothing is changed unless everything is valid.
template <typename VisitFieldsFn, typename... Options>
Status ReadFieldTable(const YamlReader& reader, VisitFieldsFn visit_fields, Options*... options) {
  std::tuple<Options...> results(*options...);
  std::vector<std::string> known;
  Status status = Status::Ok();
  const auto read = [&](auto* result) {
    visit_fields(result, [&](const char* key, auto* field) {
      known.emplace_back(key);
      if (status.ok()) status = reader.Get(key, field);
    });
  };
  std::apply([&](auto&... r) { (read(&r), ...); }, results);
  if (!status.ok()) return status;
  if (Status s = reader.CheckKnownKeys(known); !s.ok()) return s;
  const auto validate = [&](const auto& result) {
    if (!status.ok()) return;
    if (Status s = result.Validate(); !s.ok()) {
      status = Status::Error(reader.source() + ": " + reader.key_path() + ": " + s.message());
    }
  };
  std::apply([&](const auto&... r) { (validate(r), ...); }, results);
  if (!status.ok()) return status;
  std::tie(*options...) = results;
  return Status::Ok();
}

/// Every field of the tables as one mapping.
template <typename VisitFieldsFn, typename... Options>
YAML::Node FieldTableToYaml(VisitFieldsFn visit_fields, const Options&... options) {
  YAML::Node node(YAML::NodeType::Map);
  const auto write = [&](auto copy) { visit_fields(&copy, [&](const char* key, auto* field) { node[key] = *field; }); };
  (write(options), ...);
  return node;
}

}  // namespace vio::io
