#include "vio/frontend/parallax.h"

namespace vio {

ParallaxResult ComputeParallax(const TrackedFrame& older, const TrackedFrame& newer,
                               const std::optional<Eigen::Quaterniond>& R_older_newer) {
  const Eigen::Matrix3d R_newer_older =
      R_older_newer ? R_older_newer->conjugate().toRotationMatrix() : Eigen::Matrix3d::Identity();
  ParallaxResult result;
  double sum = 0.0;
  // Both feature lists are ordered by id: a merge finds the common ones in linear time.
  auto a = older.features.begin();
  auto b = newer.features.begin();
  while (a != older.features.end() && b != newer.features.end()) {
    if (a->id < b->id) {
      ++a;
    } else if (b->id < a->id) {
      ++b;
    } else {
      const Eigen::Vector3d bearing = R_newer_older * a->normalized.homogeneous();
      if (bearing.z() > 0.0) {
        sum += (bearing.hnormalized() - b->normalized).norm();
        ++result.num_common;
      }
      ++a;
      ++b;
    }
  }
  if (result.num_common > 0) result.mean_normalized = sum / result.num_common;
  return result;
}

}  // namespace vio
