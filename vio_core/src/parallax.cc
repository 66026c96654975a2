#include "vio/core/parallax.h"

namespace vio {

ParallaxResult ComputeParallax(const TrackedFrame& older, const TrackedFrame& newer,
                               const std::optional<Eigen::Quaterniond>& R_older_newer) {
  const Eigen::Matrix3d R_newer_older =
      R_older_newer ? R_older_newer->conjugate().toRotationMatrix() : Eigen::Matrix3d::Identity();
  ParallaxResult result;
  double sum = 0.0;
  ForEachCommonFeature(older, newer, [&](const FeatureObservation& a, const FeatureObservation& b) {
    const Eigen::Vector3d bearing = R_newer_older * a.normalized.homogeneous();
    if (bearing.z() > 0.0) {
      sum += (bearing.hnormalized() - b.normalized).norm();
      ++result.num_common;
    }
  });
  if (result.num_common > 0) result.mean_normalized = sum / result.num_common;
  return result;
}

}  // namespace vio
