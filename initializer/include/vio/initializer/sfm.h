#pragma once
// Stage 0: vision-only structure from motion over the keyframe window (up-to-scale poses).
//
// The first keyframe and the earliest later keyframe with enough parallax form the reference pair.
// Its relative pose comes from hypotheses of the essential matrix (five-point RANSAC) and of the
// homography (planar scenes such as a floor seen from above), scored by the cheirality and
// reprojection error of the two-view points; hypotheses that score alike (the planar twins) are
// told apart by registering a third keyframe on their points. Points are triangulated from all
// posed views (DLT, minimum parallax angle); the other keyframes are registered by PnP RANSAC with
// refinement, walking away from the pair; bundle adjustments (Ceres, Schur, Huber loss, first
// keyframe fixed) keep the drift in check and refine everything. The scale is fixed by the
// reference pair's baseline (1 unit); stage 2 finds the metric scale.

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vio/core/tracked_frame.h"
#include "vio/initializer/options.h"
#include "vio/initializer/types.h"

namespace vio {

struct SfmResult {
  InitFailure failure = InitFailure::kNone;
  std::string message;
  /// One per input keyframe, T_c0_c with c0 the first keyframe's camera frame.
  std::vector<CameraKeyframe> keyframes;
  /// Triangulated points in c0 (SfM units), by feature id.
  std::map<FeatureId, Eigen::Vector3d> points_c0;
  int reference_keyframe = 0;  ///< Second frame of the five-point pair.
  double reference_parallax_px = 0.0;
  double reprojection_rms_px = 0.0;
  int num_observations = 0;
};

/// `keyframes`: time-ordered frames with undistorted normalized coordinates (TrackedFrame::features);
/// `focal_length_px` converts the pixel thresholds of `options`.
SfmResult RunSfm(const std::vector<TrackedFrame>& keyframes, double focal_length_px, const SfmOptions& options);

}  // namespace vio
