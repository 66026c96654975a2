#include "vio/frontend/affine_alignment.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace vio {
namespace {

/// Minimum eigenvalue of the Gauss-Newton Hessian per patch pixel (grey levels^2 per pixel^2):
/// below it some warp direction is not seen by the texture (an edge, a blob, a flat patch).
constexpr double kMinHessianEigenPerPixel = 1.0;
/// Patches flatter than this (grey-level standard deviation) are noise, not texture.
constexpr double kMinPatchStd = 2.0;

/// Bilinear interpolation; the caller guarantees 0 <= x < cols - 1 and 0 <= y < rows - 1.
float Bilinear(const cv::Mat& image, double x, double y) {
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const float ax = static_cast<float>(x - x0);
  const float ay = static_cast<float>(y - y0);
  const unsigned char* r0 = image.ptr<unsigned char>(y0) + x0;
  const unsigned char* r1 = image.ptr<unsigned char>(y0 + 1) + x0;
  const float top = r0[0] + ax * (r0[1] - r0[0]);
  const float bottom = r1[0] + ax * (r1[1] - r1[0]);
  return top + ay * (bottom - top);
}

bool Interpolatable(const cv::Mat& image, const Eigen::Vector2d& p) {
  return p.x() >= 0.0 && p.y() >= 0.0 && p.x() < image.cols - 1 && p.y() < image.rows - 1;
}

/// All four corners of the warped square of half side `half_extent` inside the interpolation area;
/// the warp is affine, so the whole patch is then inside.
bool WarpedPatchInside(const cv::Mat& image, const AffineWarp& warp, double half_extent) {
  for (const double sx : {-half_extent, half_extent}) {
    for (const double sy : {-half_extent, half_extent}) {
      if (!Interpolatable(image, warp.centre + warp.A * Eigen::Vector2d(sx, sy))) return false;
    }
  }
  return true;
}

}  // namespace

bool AffineTemplate::Build(const cv::Mat& image, const Eigen::Vector2d& anchor_px, int half_size, int stride) {
  valid_ = false;
  half_size_ = half_size;
  stride_ = stride;
  const int radius = stride > 0 ? half_size / stride : 0;  // in samples
  const AffineWarp at_anchor{Eigen::Matrix2d::Identity(), anchor_px};
  // One extra pixel for the central-difference gradients.
  if (radius < 1 || !WarpedPatchInside(image, at_anchor, radius * stride + 1)) return false;
  const int side = 2 * radius + 1;
  const size_t n = static_cast<size_t>(side * side);
  values_.resize(n);
  steepest_.resize(6 * n);
  double sum = 0.0;
  double sum_sq = 0.0;
  Eigen::Matrix<double, 6, 6> hessian = Eigen::Matrix<double, 6, 6>::Zero();
  size_t k = 0;
  for (int j = -radius; j <= radius; ++j) {
    for (int i = -radius; i <= radius; ++i, ++k) {
      const double u = i * stride;
      const double v = j * stride;
      const double x = anchor_px.x() + u;
      const double y = anchor_px.y() + v;
      const double value = Bilinear(image, x, y);
      const double gx = 0.5 * (Bilinear(image, x + 1.0, y) - Bilinear(image, x - 1.0, y));
      const double gy = 0.5 * (Bilinear(image, x, y + 1.0) - Bilinear(image, x, y - 1.0));
      // d(image point)/d(params) for W(u; p) = [(1+p0) u + p2 v + p4, p1 u + (1+p3) v + p5].
      Eigen::Matrix<double, 6, 1> sd;
      sd << gx * u, gy * u, gx * v, gy * v, gx, gy;
      hessian.noalias() += sd * sd.transpose();
      for (int c = 0; c < 6; ++c) steepest_[6 * k + c] = static_cast<float>(sd[c]);
      values_[k] = static_cast<float>(value);
      sum += value;
      sum_sq += value * value;
    }
  }
  const double mean = sum / n;
  std_ = std::sqrt(std::max(0.0, sum_sq / n - mean * mean));
  for (float& value : values_) value -= static_cast<float>(mean);
  sd_sum_.setZero();
  sd_dot_.setZero();
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 6; ++c) {
      sd_sum_[c] += steepest_[6 * i + c];
      sd_dot_[c] += static_cast<double>(steepest_[6 * i + c]) * values_[i];
    }
  }
  if (std_ < kMinPatchStd) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(hessian, Eigen::EigenvaluesOnly);
  if (!(eigen.eigenvalues()[0] > kMinHessianEigenPerPixel * n)) return false;
  hessian_inv_ = hessian.inverse();
  valid_ = true;
  return true;
}

AffineAlignmentResult AlignAffine(const AffineTemplate& reference, const cv::Mat& image,
                                  const AffineAlignmentOptions& options, AffineWarp* warp) {
  AffineAlignmentResult result;
  const int stride = reference.stride();
  const int radius = reference.half_size() / stride;
  const int h = radius * stride;
  const size_t n = reference.values().size();
  const std::vector<float>& tmpl = reference.values();
  const std::vector<float>& sd = reference.steepest_descent();
  const double t_std = reference.std_dev();
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (!WarpedPatchInside(image, *warp, h)) return result;
    // One pass over the warped patch. With gain g and mean m of the warped samples w, the
    // residual is e = g (w - m) - t, so sum(s e) = g sum(s w) - g m sum(s) - sum(s t) and
    // sum(e^2) = 2 n var(t) - 2 g sum(w t) (t has zero mean): only sums of w are needed here.
    const double step_x = stride * warp->A(0, 0);
    const double step_y = stride * warp->A(1, 0);
    double sum = 0.0;
    double sum_sq = 0.0;
    double sum_wt = 0.0;
    double sw[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    size_t k = 0;
    for (int j = -radius; j <= radius; ++j) {
      // Float within a row (fast), double across rows (the sums are later differenced).
      float row_sw[6] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
      float row_sum = 0.0f;
      float row_sum_sq = 0.0f;
      float row_wt = 0.0f;
      const double v = j * stride;
      double x = warp->centre.x() - radius * step_x + v * warp->A(0, 1);
      double y = warp->centre.y() - radius * step_y + v * warp->A(1, 1);
      for (int i = -radius; i <= radius; ++i, ++k, x += step_x, y += step_y) {
        const float w = Bilinear(image, x, y);
        row_sum += w;
        row_sum_sq += w * w;
        row_wt += w * tmpl[k];
        const float* s = &sd[6 * k];
        for (int c = 0; c < 6; ++c) row_sw[c] += s[c] * w;
      }
      sum += row_sum;
      sum_sq += row_sum_sq;
      sum_wt += row_wt;
      for (int c = 0; c < 6; ++c) sw[c] += row_sw[c];
    }
    const double mean = sum / n;
    const double variance = sum_sq / n - mean * mean;
    if (!(variance > 0.0)) return result;
    // Gain and bias: the warped patch is brought to the reference's mean (zero) and contrast.
    const double gain = t_std / std::sqrt(variance);
    Eigen::Matrix<double, 6, 1> b;
    for (int c = 0; c < 6; ++c) {
      b[c] = gain * (sw[c] - mean * reference.steepest_descent_sum()[c]) - reference.steepest_descent_dot()[c];
    }
    const double residual_sq = std::max(0.0, 2.0 * n * t_std * t_std - 2.0 * gain * sum_wt);
    result.residual_ratio = std::sqrt(residual_sq / n) / t_std;
    const Eigen::Matrix<double, 6, 1> dp = reference.hessian_inverse() * b;

    // Inverse composition: warp <- warp o W(dp)^-1.
    Eigen::Matrix2d D;
    D << 1.0 + dp[0], dp[2], dp[1], 1.0 + dp[3];
    const double det = D.determinant();
    if (!(std::abs(det) > 1e-6)) return result;
    const Eigen::Matrix2d D_inv = D.inverse();
    const Eigen::Vector2d t_inv = -D_inv * Eigen::Vector2d(dp[4], dp[5]);
    const Eigen::Matrix2d A_new = warp->A * D_inv;
    const Eigen::Vector2d centre_new = warp->centre + warp->A * t_inv;
    const double centre_move = (centre_new - warp->centre).norm();
    warp->A = A_new;
    warp->centre = centre_new;
    if (centre_move < options.convergence_eps_px) {
      result.converged = WarpedPatchInside(image, *warp, h);
      return result;
    }
  }
  return result;
}

double AffineDistortion(const AffineWarp& warp) { return (warp.A - Eigen::Matrix2d::Identity()).norm(); }

}  // namespace vio
