#pragma once
// Options of the per-camera KLT feature tracker. Defaults suit EuRoC (752x480, 20 Hz, 150 features).

#include "vio/core/status.h"

namespace vio {

struct FrontendOptions {
  // --- Detection (Shi-Tomasi minimum-eigenvalue corners) ---
  /// Features kept per frame; new corners are detected only to refill up to this count.
  int max_features = 150;
  /// No two features closer than this (pixels); older tracks win.
  double min_distance_px = 30.0;
  /// Grid for coverage: each cell gets ceil(max_features / cells) features in a first pass, then
  /// textured cells fill what textureless cells left.
  int grid_cols = 8;
  int grid_rows = 5;
  /// Corners weaker than quality_level * (strongest response in the frame) are ignored. Low, because
  /// one high-contrast object (a checkerboard) must not starve the weakly textured rest of the image.
  double quality_level = 0.001;
  /// Averaging window of the structure tensor (pixels at the detection level, odd).
  int corner_block_size = 3;
  /// Pyramid level on which corners are detected (0 = full resolution; at most pyramid_levels).
  /// Level 1 costs a quarter and finds corners of the scale a tracking window sees; positions are
  /// then refined at full resolution.
  int detection_level = 1;
  /// Features closer than this to the image edge are dropped (pixels).
  double border_px = 2.0;
  /// Refine new corners to sub-pixel accuracy at full resolution (cv::cornerSubPix) so that a
  /// track starts on the corner itself rather than on the nearest pixel centre of its level.
  bool subpixel_refinement = true;

  // --- Tracking (pyramidal Lucas-Kanade) ---
  /// Pyramid levels above the full-resolution image (0 = no pyramid).
  int pyramid_levels = 3;
  /// Side of the square LK window (pixels, odd), at every pyramid level.
  int window_size_px = 13;
  int max_iterations = 30;
  /// LK stops when the update is below this (pixels).
  double convergence_eps_px = 0.01;
  /// A track survives when tracking it back (from the new position, with no knowledge of where it
  /// came from) lands within this distance of where it started (pixels).
  double fb_threshold_px = 0.5;
  /// Predict the new position from the gyro rotation when the caller supplies one.
  bool use_rotation_prediction = true;

  // --- Outlier rejection (RANSAC fundamental matrix on normalized coordinates) ---
  bool ransac_enabled = true;
  /// Point-to-epipolar-line distance (pixels), converted to normalized units with the camera's
  /// mean focal length.
  double ransac_threshold_px = 1.0;
  double ransac_confidence = 0.99;

  // --- Photometric pre-processing ---
  /// Contrast-limited adaptive histogram equalization before detection and tracking.
  bool clahe_enabled = false;
  double clahe_clip_limit = 3.0;
  /// CLAHE tiles per image side.
  int clahe_tiles = 8;

  // --- Robustness ---
  /// A gap between consecutive frames larger than this (seconds) resets the tracks: KLT cannot
  /// bridge it and stale velocities would mislead time-offset estimation.
  double max_frame_gap_s = 0.5;

  /// Every field in range; the message names the offending field.
  Status Validate() const;
};

}  // namespace vio
