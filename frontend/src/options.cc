#include <cmath>
#include <string>

#include "vio/frontend/options.h"

namespace vio {
namespace {

Status FieldError(const std::string& field, const std::string& what) {
  return Status::Error("FrontendOptions." + field + ": " + what);
}

bool IsOdd(int v) { return v % 2 == 1; }

}  // namespace

Status FrontendOptions::Validate() const {
  if (max_features < 1) return FieldError("max_features", "must be >= 1");
  if (!(min_distance_px >= 0.0) || !std::isfinite(min_distance_px)) {
    return FieldError("min_distance_px", "must be finite and >= 0");
  }
  if (grid_cols < 1 || grid_rows < 1) return FieldError("grid_cols/grid_rows", "must be >= 1");
  if (!(quality_level > 0.0 && quality_level < 1.0)) return FieldError("quality_level", "must be in (0, 1)");
  if (corner_block_size < 3 || !IsOdd(corner_block_size)) {
    return FieldError("corner_block_size", "must be odd and >= 3");
  }
  if (detection_level < 0 || detection_level > pyramid_levels) {
    return FieldError("detection_level", "must be in [0, pyramid_levels]");
  }
  if (!(border_px >= 0.0) || !std::isfinite(border_px)) return FieldError("border_px", "must be finite and >= 0");
  if (pyramid_levels < 0 || pyramid_levels > 8) return FieldError("pyramid_levels", "must be in [0, 8]");
  if (window_size_px < 5 || !IsOdd(window_size_px)) return FieldError("window_size_px", "must be odd and >= 5");
  if (max_iterations < 1) return FieldError("max_iterations", "must be >= 1");
  if (!(convergence_eps_px > 0.0) || !std::isfinite(convergence_eps_px)) {
    return FieldError("convergence_eps_px", "must be finite and > 0");
  }
  if (!(fb_threshold_px > 0.0) || !std::isfinite(fb_threshold_px)) {
    return FieldError("fb_threshold_px", "must be finite and > 0");
  }
  if (affine_half_window_px < 2 || affine_half_window_px > 32) {
    return FieldError("affine_half_window_px", "must be in [2, 32]");
  }
  if (affine_patch_stride_px < 1 || affine_patch_stride_px > affine_half_window_px) {
    return FieldError("affine_patch_stride_px", "must be in [1, affine_half_window_px]");
  }
  if (!(affine_max_distortion > 0.0) || !std::isfinite(affine_max_distortion)) {
    return FieldError("affine_max_distortion", "must be finite and > 0");
  }
  if (!(affine_max_residual > 0.0) || !std::isfinite(affine_max_residual)) {
    return FieldError("affine_max_residual", "must be finite and > 0");
  }
  if (!(ransac_threshold_px > 0.0) || !std::isfinite(ransac_threshold_px)) {
    return FieldError("ransac_threshold_px", "must be finite and > 0");
  }
  if (!(ransac_confidence > 0.0 && ransac_confidence < 1.0)) {
    return FieldError("ransac_confidence", "must be in (0, 1)");
  }
  if (!(clahe_clip_limit > 0.0) || !std::isfinite(clahe_clip_limit)) {
    return FieldError("clahe_clip_limit", "must be finite and > 0");
  }
  if (clahe_tiles < 1) return FieldError("clahe_tiles", "must be >= 1");
  if (!(max_frame_gap_s > 0.0)) return FieldError("max_frame_gap_s", "must be > 0");
  return Status::Ok();
}

}  // namespace vio
