#pragma once
// Affine (6-parameter) inverse-compositional Lucas-Kanade alignment of a small square reference
// patch into a later image, with gain and bias compensation.
//
// Why: frame-to-frame translational KLT re-anchors its template every frame, so its small errors
// under scale, rotation and perspective change add up over a track's life. Aligning against the
// patch of the frame where the track started (with a warp that can absorb that change) removes the
// accumulation; only re-anchoring the reference adds a one-off error.
//
// Coordinates: pixels, OpenCV convention (origin at the centre of the top-left pixel). A patch
// offset u (pixels, relative to the reference anchor) maps to the image point centre + A * u.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace vio {

/// Where a reference patch lies in a later image: image point = centre + A * u for patch offset u.
struct AffineWarp {
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< Image position of the reference anchor (pixels).
};

/// A reference patch with the pre-computed data of inverse-compositional alignment.
class AffineTemplate {
 public:
  /// Samples a square patch of `image` (CV_8UC1) centred on `anchor_px` (sub-pixel), reaching
  /// half_size pixels (rounded down to a multiple of `stride`) from the centre, every `stride`
  /// pixels: a sparse grid keeps the spatial support that makes the alignment well-conditioned at a
  /// fraction of the cost. Gradients are taken at full resolution at each sample. False (and the
  /// template is invalid) when the patch does not fit in the image or its texture does not
  /// constrain all six warp parameters.
  bool Build(const cv::Mat& image, const Eigen::Vector2d& anchor_px, int half_size, int stride);

  bool valid() const { return valid_; }
  int half_size() const { return half_size_; }
  int stride() const { return stride_; }
  double std_dev() const { return std_; }
  /// Zero-mean patch (grey levels), samples in row-major order.
  const Eigen::VectorXf& values() const { return values_; }
  /// Steepest-descent images: row c holds d(image)/d(param c) at every sample, in the order of
  /// values(). Rows, not per-sample groups, so that the alignment's sums are contiguous dot products.
  const Eigen::Matrix<float, 6, Eigen::Dynamic, Eigen::RowMajor>& steepest_descent() const { return steepest_; }
  const Eigen::Matrix<double, 6, 6>& hessian_inverse() const { return hessian_inv_; }
  /// steepest_descent() * values(), summed in double.
  const Eigen::Matrix<double, 6, 1>& steepest_descent_dot() const { return sd_dot_; }

 private:
  bool valid_ = false;
  int half_size_ = 0;
  int stride_ = 1;
  double std_ = 0.0;  ///< Standard deviation of the patch (grey levels).
  Eigen::VectorXf values_;
  Eigen::Matrix<float, 6, Eigen::Dynamic, Eigen::RowMajor> steepest_;
  Eigen::Matrix<double, 6, 6> hessian_inv_ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> sd_dot_ = Eigen::Matrix<double, 6, 1>::Zero();
};

struct AffineAlignmentOptions {
  int max_iterations = 30;
  /// Stop when the patch centre moves less than this in one step (pixels).
  double convergence_eps_px = 0.01;
};

struct AffineAlignmentResult {
  bool converged = false;  ///< Within max_iterations, the patch stayed inside the image.
  /// RMS photometric residual after gain/bias compensation, relative to the reference patch's
  /// standard deviation (0 = perfect match, about 1.4 = unrelated texture).
  double residual_ratio = 0.0;
};

/// Refines `warp` (in: initial guess, e.g. the frame-to-frame KLT position and the previous A) so
/// that image(warp(u)) matches the reference patch up to gain and bias.
/// `image`: CV_8UC1. `reference` must be valid. `warp` is updated even when not converged.
AffineAlignmentResult AlignAffine(const AffineTemplate& reference, const cv::Mat& image,
                                  const AffineAlignmentOptions& options, AffineWarp* warp);

/// Distortion of a warp away from a pure translation: Frobenius norm of A - I.
double AffineDistortion(const AffineWarp& warp);

}  // namespace vio
