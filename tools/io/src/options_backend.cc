#include "vio/io/options_backend.h"

#include <string>
#include <vector>

namespace vio::io {
namespace {

// One table per struct drives reading and writing so the two cannot drift apart.
template <typename Visitor>
void VisitFields(MarginalizationOptions* o, Visitor&& visit) {
  visit("relative_eigenvalue_threshold", &o->relative_eigenvalue_threshold);
}

template <typename Options>
Status ReadFields(const YamlReader& reader, Options* options) {
  std::vector<std::string> known;
  Status status = Status::Ok();
  VisitFields(options, [&](const char* key, auto* field) {
    known.push_back(key);
    if (status.ok()) status = reader.Get(key, field);
  });
  if (!status.ok()) return status;
  return reader.CheckKnownKeys(known);
}

template <typename Options>
YAML::Node FieldsToYaml(const Options& options) {
  Options copy = options;
  YAML::Node node(YAML::NodeType::Map);
  VisitFields(&copy, [&](const char* key, auto* field) { node[key] = *field; });
  return node;
}

constexpr const char* kMarginalization = "marginalization";

}  // namespace

Status ReadBackendOptions(const YamlReader& reader, BackendOptions* options) {
  BackendOptions result = *options;
  if (Status s = reader.CheckKnownKeys({kMarginalization}); !s.ok()) return s;
  if (Status s = ReadFields(reader.Child(kMarginalization), &result.marginalization); !s.ok()) return s;
  if (Status s = result.Validate(); !s.ok()) {
    return Status::Error(reader.source() + ": " + reader.key_path() + ": " + s.message());
  }
  *options = result;
  return Status::Ok();
}

YAML::Node BackendOptionsToYaml(const BackendOptions& options) {
  YAML::Node node(YAML::NodeType::Map);
  node[kMarginalization] = FieldsToYaml(options.marginalization);
  return node;
}

}  // namespace vio::io
