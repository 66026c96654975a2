#pragma once
// Keyframe support: how far features moved between two frames of the same camera.

#include <optional>

#include <Eigen/Geometry>

#include "vio/core/tracked_frame.h"

namespace vio {

struct ParallaxResult {
  int num_common = 0;  ///< Features present in both frames (matched by id).
  /// Mean displacement on the normalized image plane (unitless; multiply by the focal length for
  /// pixels, e.g. the tracker's focal_length_px()). Zero when num_common == 0.
  double mean_normalized = 0.0;
};

/// Calls f(older_feature, newer_feature) for every feature id present in both frames, in id order.
/// TrackedFrame::features is ordered by id, so a merge finds the common features in linear time.
template <typename F>
void ForEachCommonFeature(const TrackedFrame& older, const TrackedFrame& newer, F&& f) {
  auto a = older.features.begin();
  auto b = newer.features.begin();
  while (a != older.features.end() && b != newer.features.end()) {
    if (a->id < b->id) {
      ++a;
    } else if (b->id < a->id) {
      ++b;
    } else {
      f(*a, *b);
      ++a;
      ++b;
    }
  }
}

/// Mean parallax of the features common to `older` and `newer`. With `R_older_newer` (rotation of
/// the newer camera frame in the older one: p_older = R_older_newer * p_newer), the older bearings
/// are first rotated into the newer frame so that only translation-induced parallax remains.
/// Features whose rotated bearing points behind the newer camera are skipped.
ParallaxResult ComputeParallax(const TrackedFrame& older, const TrackedFrame& newer,
                               const std::optional<Eigen::Quaterniond>& R_older_newer = std::nullopt);

}  // namespace vio
