#pragma once
// Camera projection models. Camera frame `c`: z forward, x right, y down; pixels (u, v) with the
// origin at the centre of the top-left pixel (OpenCV's convention).
//
// Parameter vectors (intrinsics + distortion), in this order:
//   kPinholeRadtan  (EuRoC "pinhole" + "radial-tangential"): fx fy cx cy k1 k2 p1 p2
//   kKannalaBrandt  (Kalibr "pinhole" + "equidistant"):      fx fy cx cy k1 k2 k3 k4

#include <memory>
#include <string>

#include <Eigen/Core>

#include "vio/core/status.h"

namespace vio {

enum class CameraModelType { kPinholeRadtan, kKannalaBrandt };

/// "pinhole-radtan" / "kannala-brandt" (as written in configs).
std::string ToString(CameraModelType type);
StatusOr<CameraModelType> CameraModelTypeFromString(const std::string& name);

class CameraModel {
 public:
  using Jacobian2x3 = Eigen::Matrix<double, 2, 3>;
  using Jacobian2xN = Eigen::Matrix<double, 2, Eigen::Dynamic>;

  virtual ~CameraModel() = default;

  /// Checks sizes and values (positive focal lengths, image size, finite numbers).
  static StatusOr<std::unique_ptr<CameraModel>> Create(CameraModelType type, int width, int height,
                                                       const Eigen::VectorXd& params);

  virtual CameraModelType type() const = 0;
  virtual std::unique_ptr<CameraModel> Clone() const = 0;
  int width() const { return width_; }
  int height() const { return height_; }
  const Eigen::VectorXd& params() const { return params_; }
  int num_params() const { return static_cast<int>(params_.size()); }
  /// (fx + fy) / 2 in pixels: converts pixel thresholds and sigmas to the normalized image plane.
  double mean_focal_length_px() const { return 0.5 * (params_[0] + params_[1]); }
  /// Replaces intrinsics (online calibration); same size required.
  void set_params(const Eigen::VectorXd& params);

  /// Projects a point in the camera frame to pixels. Returns false when the point is behind the
  /// camera (z <= 0, for both models) or outside the model's valid domain: the radius (radtan) or
  /// angle from the optical axis (Kannala-Brandt) up to which the distortion is monotonic.
  /// Jacobians are optional; `d_uv_d_params` is resized to 2 x num_params(), columns in the
  /// parameter order above.
  virtual bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv, Jacobian2x3* d_uv_d_point = nullptr,
                       Jacobian2xN* d_uv_d_params = nullptr) const = 0;

  /// Back-projects a pixel to a unit-norm bearing in the camera frame (iterative inverse of the
  /// distortion, residual below 1e-10 on the normalized image plane). Returns false when the
  /// inversion does not converge or the pixel lies outside the image of the valid domain (for
  /// Kannala-Brandt this excludes pixels seen more than 90 degrees off the optical axis).
  /// Pixels outside [0, width) x [0, height) are accepted if the model can invert them.
  virtual bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing) const = 0;

  /// Undistorted normalized image coordinates (x/z, y/z) of a pixel; false when z <= 0 or failed.
  bool PixelToNormalized(const Eigen::Vector2d& uv, Eigen::Vector2d* xy) const;

  bool InImage(const Eigen::Vector2d& uv, double border = 0.0) const {
    return uv.x() >= border && uv.y() >= border && uv.x() <= width_ - 1 - border && uv.y() <= height_ - 1 - border;
  }

 protected:
  CameraModel(int width, int height, Eigen::VectorXd params)
      : width_(width), height_(height), params_(std::move(params)) {}

  /// Called by set_params after params_ changed, so that a model can refresh quantities derived
  /// from its parameters (e.g. the bound of its monotonic distortion domain).
  virtual void OnParamsChanged() {}

  int width_;
  int height_;
  Eigen::VectorXd params_;
};

}  // namespace vio
