#include "vio/io/options_pipeline.h"

#include "vio/io/options_backend.h"
#include "vio/io/options_frontend.h"
#include "vio/io/options_initializer.h"

namespace vio::io {
namespace {

constexpr const char* kFrontend = "frontend";
constexpr const char* kInitializer = "initializer";
constexpr const char* kBackend = "backend";

}  // namespace

Status ReadPipelineOptions(const YamlReader& reader, PipelineOptions* options) {
  if (Status s = reader.CheckKnownKeys({kFrontend, kInitializer, kBackend}); !s.ok()) return s;
  if (Status s = ReadFrontendOptions(reader.Child(kFrontend), &options->frontend); !s.ok()) return s;
  if (Status s = ReadInitializerOptions(reader.Child(kInitializer), &options->initializer); !s.ok()) return s;
  return ReadBackendOptions(reader.Child(kBackend), &options->backend);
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
  node[kFrontend] = FrontendOptionsToYaml(options.frontend);
  node[kInitializer] = InitializerOptionsToYaml(options.initializer);
  node[kBackend] = BackendOptionsToYaml(options.backend);
  return node;
}

}  // namespace vio::io
