#include "vio/core/pose_interpolation.h"

#include <algorithm>

namespace vio {

std::optional<Pose> InterpolatePose(const std::vector<double>& times, const std::vector<Pose>& poses, double t) {
  if (times.empty() || times.size() != poses.size() || t < times.front() || t > times.back()) return std::nullopt;
  const auto upper = std::upper_bound(times.begin(), times.end(), t);
  if (upper == times.end()) return poses.back();
  const size_t i1 = static_cast<size_t>(upper - times.begin());
  const size_t i0 = i1 - 1;
  const double alpha = (t - times[i0]) / (times[i1] - times[i0]);
  return se3::InterpolateSo3xR3(poses[i0], poses[i1], alpha);
}

}  // namespace vio
