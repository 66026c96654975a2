#pragma once
// Options of the whole monocular pipeline (vio/backend/pipeline.h): one aggregate per module.
// YAML mapping: vio/io/options_pipeline.h (sections `frontend:`, `initializer:`, `backend:`);
// commented defaults: configs/euroc_mono.yaml.

#include "vio/backend/options.h"
#include "vio/core/status.h"
#include "vio/frontend/options.h"
#include "vio/initializer/options.h"

namespace vio {

struct PipelineOptions {
  FrontendOptions frontend;
  InitializerOptions initializer;
  BackendOptions backend;

  /// Every section valid; the message names the section and the failing field.
  Status Validate() const;
};

}  // namespace vio
