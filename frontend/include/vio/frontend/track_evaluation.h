#pragma once
// Geometric consistency of tracks against known camera poses (groundtruth or simulation), used by
// vio_track and the tests. Errors are in undistorted pixels: normalized coordinates scaled by the
// camera's fx, fy (both camera models keep fx fy cx cy first).

#include <optional>
#include <unordered_map>
#include <vector>

#include <memory>

#include <Eigen/Core>

#include "vio/core/camera.h"
#include "vio/core/se3.h"
#include "vio/frontend/feature_tracker.h"

namespace vio {

/// Symmetric point-to-epipolar-line distance (pixels, mean of both images) of a correspondence
/// with normalized coordinates `x_a`, `x_b`, given the relative pose T_a_b (p_a = T_a_b * p_b):
/// the essential matrix is E = [p_a_b]x R_a_b with x_a^T E x_b = 0. Still defined for an almost
/// pure rotation, but then the line direction follows the (noisy) baseline direction.
/// nullopt when the baseline is exactly zero.
std::optional<double> EpipolarDistancePx(const Eigen::Vector2d& x_a, const Eigen::Vector2d& x_b, const Pose& T_a_b,
                                         double fx, double fy);

/// Distance (pixels) between x_b and x_a rotated into b (ignores translation: exact only for
/// distant points or a pure rotation). nullopt when the rotated bearing is behind camera b.
std::optional<double> RotationOnlyErrorPx(const Eigen::Vector2d& x_a, const Eigen::Vector2d& x_b,
                                          const Eigen::Quaterniond& R_a_b, double fx, double fy);

/// Per-correspondence errors between consecutive (or any two) frames of one camera.
struct TrackGeometryErrors {
  std::vector<double> epipolar_px;
  std::vector<double> rotation_only_px;
  std::vector<double> baseline_m;  ///< |p_a_b| of each accumulated frame pair.
};

/// Appends the errors of every feature id present in both `a` and `b`; T_a_b is camera b in camera a.
void AccumulateTrackGeometryErrors(const TrackedFrame& a, const TrackedFrame& b, const Pose& T_a_b,
                                   const CameraModel& camera, TrackGeometryErrors* errors);

/// Figures of a whole tracked sequence (what vio_track writes to summary.json).
struct TrackSequenceSummary {
  int frames = 0;
  double features_per_frame_mean = 0.0;
  /// Over all tracks, each counted once with its final length (frames).
  double track_length_mean = 0.0;
  double track_length_median = 0.0;
  /// rejected_ransac / (tracks that entered RANSAC), over the sequence.
  double ransac_reject_ratio = 0.0;
  /// rejected_fb / (tracks LK followed), over the sequence.
  double fb_reject_ratio = 0.0;
  /// Present when camera poses were given for consecutive frames.
  std::optional<double> epipolar_error_px_median;
  std::optional<double> epipolar_error_px_p95;
  std::optional<double> rotation_only_error_px_median;
  std::optional<double> baseline_m_median;
};

/// Accumulates the frames of one tracker, in order.
class TrackSequenceStats {
 public:
  explicit TrackSequenceStats(const CameraModel& camera) : camera_(camera.Clone()) {}

  /// `T_w_c`: camera pose at the frame's time (groundtruth), when known. Geometric errors are
  /// computed between consecutive frames that both have a pose.
  void Add(const TrackedFrame& frame, const std::optional<Pose>& T_w_c = std::nullopt);

  TrackSequenceSummary Summary() const;
  const TrackGeometryErrors& geometry_errors() const { return errors_; }

 private:
  std::unique_ptr<CameraModel> camera_;
  std::optional<TrackedFrame> previous_;
  std::optional<Pose> previous_T_w_c_;
  std::unordered_map<FeatureId, int> track_lengths_;
  int frames_ = 0;
  long long features_ = 0;
  long long ransac_candidates_ = 0;
  long long ransac_rejected_ = 0;
  long long fb_candidates_ = 0;
  long long fb_rejected_ = 0;
  TrackGeometryErrors errors_;
};

}  // namespace vio
