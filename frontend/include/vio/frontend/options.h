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
  int max_iterations = 10;
  /// LK stops when the update is below this (pixels). Coarse, because with affine_refinement the
  /// final sub-pixel position comes from the reference-patch alignment; without it, use 0.01.
  double convergence_eps_px = 0.05;
  /// A track survives when tracking it back (from the new position, with no knowledge of where it
  /// came from) lands within this distance of where it started (pixels).
  double fb_threshold_px = 0.5;
  /// Predict the new position from the gyro rotation when the caller supplies one.
  bool use_rotation_prediction = true;

  // --- Drift-free refinement (affine Lucas-Kanade against each track's reference patch) ---
  /// After the frame-to-frame step, align each track's reference patch (taken where it was
  /// detected or last re-anchored) with a 6-parameter affine warp, so that KLT's per-frame errors
  /// under scale, rotation and perspective change do not accumulate over the track's life.
  bool affine_refinement = true;
  /// Half side of the reference patch (pixels).
  int affine_half_window_px = 9;
  /// Spacing of the reference patch's samples (pixels). 2 costs a quarter but, with fewer samples,
  /// doubles the whole-track error on noisy images.
  int affine_patch_stride_px = 1;
  /// Re-anchor the reference (take a new patch where the track is now) when the warp's Frobenius
  /// distance from the identity exceeds this: strongly warped patches align less reliably.
  double affine_max_distortion = 0.5;
  /// Alignment fails when its RMS residual (after gain/bias compensation) exceeds this fraction of
  /// the reference patch's standard deviation; the track then keeps its KLT position and its
  /// reference is re-anchored there.
  double affine_max_residual = 0.5;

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
