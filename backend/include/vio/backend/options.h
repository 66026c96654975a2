#pragma once
// Options of the backend module (YAML mapping: vio/io/options_backend.h, defaults in
// configs/euroc_mono.yaml).

#include "vio/backend/marginalization.h"
#include "vio/core/status.h"

namespace vio {

struct BackendOptions {
  MarginalizationOptions marginalization;

  /// Every nested option valid; the message names the failing field.
  Status Validate() const;
};

}  // namespace vio
