#pragma once
// Stillness on the image side: how much a camera moved between two frames, told apart from
// feature noise.
//
// The mean feature displacement cannot tell a still camera under pixel noise from a moving one:
// each feature's noise adds to it, so with sigma = 1 px per coordinate and frame a still camera
// already shows sigma * sqrt(2) * sqrt(pi / 2) = 1.8 px, whatever the number of features. A rigid
// motion instead moves all features coherently: over a plane (and for any scene under rotation)
// its instantaneous motion field on the normalized image plane is the 8-parameter quadratic field
//   u = a0 + a1 x + a2 y + a6 x^2 + a7 x y,   v = a3 + a4 x + a5 y + a6 x y + a7 y^2
// (Longuet-Higgins). Fitted to N features by least squares, independent noise of variance s^2 per
// coordinate contributes only 8 s^2 / N to the mean squared fitted displacement, and the residuals
// measure s^2; removing that part leaves an estimate of the camera's own image motion whose noise
// floor shrinks like 1/sqrt(N). Depth variation leaves part of a translation's parallax in the
// residuals, but its mean over the features (a translation moves every point the same way, by
// t / depth) stays in the field.

#include "vio/core/tracked_frame.h"

namespace vio {

struct ImageMotion {
  int num_common = 0;  ///< Features present in both frames (matched by id).
  /// False with fewer than 8 common features (no noise estimate beside the 8 parameters).
  bool valid = false;
  /// RMS over the common features of the fitted field's displacement, less the part the residual
  /// noise explains (normalized image units; multiply by the focal length for pixels).
  double motion_rms = 0.0;
  /// Robust per-coordinate standard deviation of the residuals (normalized units): the noise of a
  /// displacement, i.e. sqrt(2) times the per-frame feature noise, plus unmodelled parallax.
  double residual_sigma = 0.0;
};

/// Fits the motion field from `older` to `newer` (normalized coordinates of features matched by id)
/// by iteratively reweighted least squares (Huber weights on the residual norm, scale from its
/// median), so that a few bad tracks neither enter the field nor inflate the noise estimate.
ImageMotion MeasureImageMotion(const TrackedFrame& older, const TrackedFrame& newer);

}  // namespace vio
