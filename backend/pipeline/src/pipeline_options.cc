#include "vio/backend/pipeline_options.h"

namespace vio {

Status PipelineOptions::Validate() const {
  if (Status s = frontend.Validate(); !s.ok()) return Status::Error("frontend: " + s.message());
  if (Status s = initializer.Validate(); !s.ok()) return Status::Error("initializer: " + s.message());
  if (Status s = backend.Validate(); !s.ok()) return Status::Error("backend: " + s.message());
  return Status::Ok();
}

}  // namespace vio
