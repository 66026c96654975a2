#pragma once
// The measurement every stage after the frontend reads: one camera image reduced to tracked
// features. Produced by a tracker (vio/frontend/feature_tracker.h), a simulator or another
// frontend; consumed by the initializer and the estimators.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace vio {

/// Unique within one tracker, never reused, increasing with the time a feature was first seen.
using FeatureId = std::int64_t;

/// One feature in one frame.
struct FeatureObservation {
  FeatureId id = 0;
  /// Raw (distorted) pixel position, OpenCV convention (origin at the centre of the top-left pixel).
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  /// Undistorted normalized image coordinates (x/z, y/z) in the camera frame.
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();
  /// Frames this feature has been seen in, this one included (1 for a new feature).
  int track_length = 1;
  /// Velocity on the normalized image plane (1/s) from the previous frame; zero for new features.
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  /// Index of the camera that saw it, in the sensors' camera list (e.g. PipelineSensors::cameras).
  int camera = 0;
};

/// What happened to the features of the previous frame, and how many were added.
struct FrameStats {
  int tracked = 0;          ///< Carried over from the previous frame (after all checks).
  int detected = 0;         ///< New features.
  int lost_klt = 0;         ///< LK failed, left the image, or landed in the mask.
  int rejected_fb = 0;      ///< Failed the forward-backward check.
  int rejected_ransac = 0;  ///< Outliers of the fundamental-matrix RANSAC.
  int removed_crowded = 0;  ///< Converged onto an older track (closer than min_distance_px).
  bool reset = false;       ///< Tracks were dropped (first frame or a time gap).
};

struct TrackedFrame {
  double t = 0.0;                            ///< Camera-clock time (s) of the image.
  std::vector<FeatureObservation> features;  ///< Ordered by id.
  FrameStats stats;
};

}  // namespace vio
