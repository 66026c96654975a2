#include "vio/backend/options.h"

namespace vio {

Status BackendOptions::Validate() const { return marginalization.Validate(); }

}  // namespace vio
