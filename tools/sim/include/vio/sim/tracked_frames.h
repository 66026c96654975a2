#pragma once
// Simulated observations in the form the frontend delivers them (vio::TrackedFrame), so that the
// initializer, the estimator and the pipeline can be fed at feature level.

#include <vector>

#include "vio/core/camera.h"
#include "vio/frontend/feature_tracker.h"
#include "vio/sim/simulator.h"

namespace vio::sim {

/// Which simulated pixel position a feature reports.
enum class PixelSource {
  kIdeal,  ///< the exact projection
  kNoisy,  ///< with FeatureOptions::pixel_noise_sigma
};

/// `frame` of `sequence` as a tracker output: feature id = landmark id, undistorted normalized
/// coordinates through `camera` (the frame's camera model; features it cannot undistort are
/// skipped), features ordered by id. With `previous` (the same camera's preceding frame), track
/// lengths continue and velocities are backward differences, as FeatureTracker reports them.
TrackedFrame ToTrackedFrame(const SimulatedSequence& sequence, const FeatureFrame& frame, const CameraModel& camera,
                            PixelSource source, const TrackedFrame* previous = nullptr);

/// Every frame of camera `camera` (an index into sequence.truth.cameras), each continuing the one
/// before it.
std::vector<TrackedFrame> ToTrackedFrames(const SimulatedSequence& sequence, int camera, PixelSource source);

}  // namespace vio::sim
