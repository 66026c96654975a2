#include "vio/frontend/affine_alignment.h"

#include <algorithm>
#include <cmath>
#include <vector>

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

/// Samples the patch of `reference`'s layout (row-major, `radius` samples either side of the
/// centre) through `warp` into `samples`. The caller checked that the warped patch is inside.
void SampleWarpedPatch(const cv::Mat& image, const AffineWarp& warp, int radius, int stride,
                       Eigen::VectorXf* samples) {
  const double step_x = stride * warp.A(0, 0);
  const double step_y = stride * warp.A(1, 0);
  float* out = samples->data();
  for (int j = -radius; j <= radius; ++j) {
    const double v = j * stride;
    double x = warp.centre.x() - radius * step_x + v * warp.A(0, 1);
    double y = warp.centre.y() - radius * step_y + v * warp.A(1, 1);
    for (int i = -radius; i <= radius; ++i, x += step_x, y += step_y) *out++ = Bilinear(image, x, y);
  }
}

}  // namespace

bool AffineTemplate::Build(const cv::Mat& image, const Eigen::Vector2d& anchor_px, int half_size, int stride) {
  valid_ = false;
  half_size_ = half_size;
  stride_ = stride;
  const int radius = stride > 0 ? half_size / stride : 0;  // in samples
  const int h = radius * stride;
  const AffineWarp at_anchor{Eigen::Matrix2d::Identity(), anchor_px};
  // One extra pixel for the central-difference gradients.
  if (radius < 1 || !WarpedPatchInside(image, at_anchor, h + 1)) return false;
  // Every sample and its gradient neighbours lie on the unit grid through the anchor, so one
  // interpolation per grid pixel serves them all.
  const int dense_side = 2 * h + 3;
  std::vector<float> dense(static_cast<size_t>(dense_side * dense_side));
  const double x_start = anchor_px.x() - (h + 1);
  const double y_start = anchor_px.y() - (h + 1);
  for (int yy = 0; yy < dense_side; ++yy) {
    for (int xx = 0; xx < dense_side; ++xx) dense[yy * dense_side + xx] = Bilinear(image, x_start + xx, y_start + yy);
  }
  const auto at = [&](int u, int v) { return static_cast<double>(dense[(v + h + 1) * dense_side + u + h + 1]); };

  const int side = 2 * radius + 1;
  const Eigen::Index n = side * side;
  values_.resize(n);
  Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor> sd(6, n);
  Eigen::Index k = 0;
  for (int j = -radius; j <= radius; ++j) {
    for (int i = -radius; i <= radius; ++i, ++k) {
      const int u = i * stride;
      const int v = j * stride;
      const double gx = 0.5 * (at(u + 1, v) - at(u - 1, v));
      const double gy = 0.5 * (at(u, v + 1) - at(u, v - 1));
      // d(image point)/d(params) for W(u; p) = [(1+p0) u + p2 v + p4, p1 u + (1+p3) v + p5].
      sd.col(k) << gx * u, gy * u, gx * v, gy * v, gx, gy;
      values_[k] = static_cast<float>(at(u, v));
    }
  }
  const double mean = values_.cast<double>().mean();
  values_.array() -= static_cast<float>(mean);
  std_ = std::sqrt(values_.cast<double>().squaredNorm() / n);
  steepest_ = sd.cast<float>();
  sd_dot_ = steepest_.cast<double>() * values_.cast<double>();
  if (std_ < kMinPatchStd) return false;
  const Eigen::Matrix<double, 6, 6> hessian = sd * sd.transpose();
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
  const Eigen::VectorXf& tmpl = reference.values();
  const Eigen::Index n = tmpl.size();
  const double t_std = reference.std_dev();
  Eigen::VectorXf warped(n);
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (!WarpedPatchInside(image, *warp, h)) return result;
    SampleWarpedPatch(image, *warp, radius, stride, &warped);
    // With gain g and mean m of the warped samples w, the residual is e = g (w - m) - t, so
    // sum(s e) = g sum(s (w - m)) - sum(s t) and sum(e^2) = 2 n var(t) - 2 g sum((w - m) t)
    // (t has zero mean). Centring w first keeps these float sums free of cancellation.
    const double mean = warped.cast<double>().mean();
    warped.array() -= static_cast<float>(mean);
    const double variance = static_cast<double>(warped.squaredNorm()) / n;
    if (!(variance > 0.0)) return result;
    // Gain and bias: the warped patch is brought to the reference's mean (zero) and contrast.
    const double gain = t_std / std::sqrt(variance);
    const Eigen::Matrix<double, 6, 1> b =
        gain * (reference.steepest_descent() * warped).cast<double>() - reference.steepest_descent_dot();
    const double residual_sq = std::max(0.0, 2.0 * n * t_std * t_std - 2.0 * gain * warped.dot(tmpl));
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
