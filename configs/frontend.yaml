# Visual frontend (vio::FrontendOptions): per-camera KLT tracking. Defaults suit EuRoC
# (752x480, 20 Hz). Every key is optional; unknown keys are errors.
frontend:
  # --- Detection: Shi-Tomasi corners on a grid with a minimum-distance mask ---
  max_features: 150          # features kept per frame; new corners only refill up to this
  min_distance_px: 30.0      # no two features closer than this; older tracks win
  grid_cols: 8               # coverage grid: each cell first gets ceil(max_features / cells)
  grid_rows: 5
  quality_level: 0.001       # ignore corners weaker than this fraction of the strongest
  corner_block_size: 3       # structure-tensor window (odd, pixels at the detection level)
  detection_level: 1         # pyramid level for detection (0 = full resolution; 1 is 4x cheaper)
  border_px: 2.0             # drop features this close to the image edge
  subpixel_refinement: true  # cornerSubPix on new corners

  # --- Tracking: pyramidal Lucas-Kanade with a forward-backward check ---
  pyramid_levels: 3          # levels above full resolution (0 = none)
  window_size_px: 13         # LK window side (odd), at every level
  max_iterations: 30
  convergence_eps_px: 0.01   # LK stops below this update
  fb_threshold_px: 0.5       # max distance after tracking forward and back
  use_rotation_prediction: true  # seed LK with the gyro rotation when given

  # --- Outliers: RANSAC fundamental matrix on undistorted normalized coordinates ---
  ransac_enabled: true
  ransac_threshold_px: 1.0   # point-to-epipolar-line distance, divided by the mean focal length
  ransac_confidence: 0.99

  # --- Photometric pre-processing ---
  clahe_enabled: false       # turn on for dark or changing exposure
  clahe_clip_limit: 3.0
  clahe_tiles: 8             # tiles per image side

  # --- Robustness ---
  max_frame_gap_s: 0.5       # a larger gap between frames resets the tracks
