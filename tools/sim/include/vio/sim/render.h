#pragma once
// Per-pixel ray casting of the simulated scene through a camera's exact projection model.
//
// Each pixel's bearing is CameraModel::Unproject of its centre (pixel (0, 0) is the centre of the
// top-left pixel), computed once per camera; a frame then costs one rotation, one ray-box
// intersection and an analytically box-filtered texture lookup per pixel (no virtual calls, no
// allocations, plain loops the compiler vectorizes). The filter footprint is the pixel's solid
// angle projected on the wall, so edges are anti-aliased and their sub-pixel position is preserved.

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "vio/core/calibration.h"
#include "vio/core/camera.h"
#include "vio/core/se3.h"
#include "vio/core/status.h"
#include "vio/sim/scene.h"

namespace vio::sim {

/// Image-level effects applied after the noise-free rendering (all off by default).
struct RenderOptions {
  double pixel_noise_sigma = 0.0;  ///< Additive Gaussian noise, grey levels.
  double blur_sigma_px = 0.0;      ///< Gaussian blur, pixels (0 = none).
  /// Exposure change: grey values scale by 1 + amplitude * sin(2 pi t / period), t the exposure time.
  double exposure_amplitude = 0.0;
  double exposure_period_s = 8.0;

  Status Validate() const;
};

class Renderer {
 public:
  /// Precomputes the bearing table of `camera`; fails when the camera model is invalid. Pixels whose
  /// Unproject fails (outside the model's domain) render black.
  static StatusOr<Renderer> Create(const CameraCalibration& camera);

  int width() const { return width_; }
  int height() const { return height_; }

  /// Noise-free view of `scene` from a camera at T_w_c, grey values scaled by `gain`.
  /// `image` becomes CV_8UC1 of the camera's size (reallocated only when the size differs).
  void Render(const Scene& scene, const Pose& T_w_c, cv::Mat* image, double gain = 1.0) const;

  /// Fraction of pixels whose bearing is valid (1 for usual lenses).
  double valid_fraction() const;

 private:
  Renderer() = default;

  int width_ = 0;
  int height_ = 0;
  /// Per pixel, row-major: unit bearing in the camera frame (x, y, z planes) and the pixel's
  /// angular size (rad); invalid pixels have a zero bearing.
  std::vector<float> bx_, by_, bz_, pixel_angle_;
};

}  // namespace vio::sim
