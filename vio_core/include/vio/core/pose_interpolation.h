#pragma once
// Poses of a sampled trajectory (e.g. groundtruth) at arbitrary times.

#include <optional>
#include <vector>

#include "vio/core/se3.h"

namespace vio {

/// Pose at time `t` (s) interpolated on SO(3) x R3 (se3::InterpolateSo3xR3) between the bracketing
/// samples; `times` (s) strictly increasing and parallel to `poses`, in any one frame convention
/// (typically T_w_b). nullopt outside [times.front(), times.back()] or when the sizes differ.
std::optional<Pose> InterpolatePose(const std::vector<double>& times, const std::vector<Pose>& poses, double t);

}  // namespace vio
