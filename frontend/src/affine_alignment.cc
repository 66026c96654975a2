#include "vio/frontend/affine_alignment.h"

#include <algorithm>
#include <cmath>
#include <cstring>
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

/// Independent partial sums of the double reductions below: compilers keep a floating-point sum in
/// its written order, so one accumulator would serialize the loop on the adder's latency.
constexpr int kPartialSums = 8;

/// sum_i a[i] * b[i] in double.
double DotInDouble(const float* a, const float* b, Eigen::Index n) {
  double partial[kPartialSums] = {};
  Eigen::Index i = 0;
  for (; i + kPartialSums <= n; i += kPartialSums) {
    for (int k = 0; k < kPartialSums; ++k) partial[k] += static_cast<double>(a[i + k]) * b[i + k];
  }
  for (; i < n; ++i) partial[0] += static_cast<double>(a[i]) * b[i];
  double sum = 0.0;
  for (const double p : partial) sum += p;
  return sum;
}

/// sum_i a[i] in double.
double SumInDouble(const float* a, Eigen::Index n) {
  double partial[kPartialSums] = {};
  Eigen::Index i = 0;
  for (; i + kPartialSums <= n; i += kPartialSums) {
    for (int k = 0; k < kPartialSums; ++k) partial[k] += a[i + k];
  }
  for (; i < n; ++i) partial[0] += a[i];
  double sum = 0.0;
  for (const double p : partial) sum += p;
  return sum;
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

/// Samples per pass of SampleWarpedPatch (bounded stack buffers for any patch size).
constexpr int kSampleChunk = 64;

/// Samples the patch of `reference`'s layout (row-major, `radius` samples either side of the
/// centre) through `warp` into `samples`. The caller checked that the warped patch is inside.
/// Each run of samples goes through three passes so that the compiler vectorizes the arithmetic
/// ones; only the pixel loads are scalar. Coordinates are single precision: below 4096 pixels they
/// are exact to 2.5e-4 pixels, far below what the alignment resolves.
void SampleWarpedPatch(const cv::Mat& image, const AffineWarp& warp, int radius, int stride, float* samples) {
  const int side = 2 * radius + 1;
  const float step_x = static_cast<float>(stride * warp.A(0, 0));
  const float step_y = static_cast<float>(stride * warp.A(1, 0));
  const unsigned char* data = image.data;
  const size_t pitch = image.step[0];
  // Rounding may put a sample on the last column or row; its right or lower neighbour then gets
  // weight ~0 but must still be inside the image.
  const int max_x0 = image.cols - 2;
  const int max_y0 = image.rows - 2;
  int x0[kSampleChunk], y0[kSampleChunk];
  float ax[kSampleChunk], ay[kSampleChunk];
  // Horizontal neighbour pairs (x0, x0 + 1) of the upper and lower row, copied two bytes at a time.
  unsigned char upper[2 * kSampleChunk], lower[2 * kSampleChunk];
  for (int j = -radius; j <= radius; ++j) {
    const double v = j * stride;
    const double row_x = warp.centre.x() - radius * stride * warp.A(0, 0) + v * warp.A(0, 1);
    const double row_y = warp.centre.y() - radius * stride * warp.A(1, 0) + v * warp.A(1, 1);
    for (int begin = 0; begin < side; begin += kSampleChunk) {
      const int count = std::min(kSampleChunk, side - begin);
      float* out = samples + static_cast<size_t>(j + radius) * side + begin;
      const float x_start = static_cast<float>(row_x + begin * static_cast<double>(step_x));
      const float y_start = static_cast<float>(row_y + begin * static_cast<double>(step_y));
      for (int i = 0; i < count; ++i) {
        const float x = x_start + static_cast<float>(i) * step_x;
        const float y = y_start + static_cast<float>(i) * step_y;
        x0[i] = std::min(static_cast<int>(x), max_x0);
        y0[i] = std::min(static_cast<int>(y), max_y0);
        ax[i] = x - static_cast<float>(x0[i]);
        ay[i] = y - static_cast<float>(y0[i]);
      }
      for (int i = 0; i < count; ++i) {
        const unsigned char* r0 = data + static_cast<size_t>(y0[i]) * pitch + x0[i];
        const unsigned char* r1 = r0 + pitch;
        std::memcpy(upper + 2 * i, r0, 2);
        std::memcpy(lower + 2 * i, r1, 2);
      }
      for (int i = 0; i < count; ++i) {
        const float top =
            static_cast<float>(upper[2 * i]) + ax[i] * static_cast<float>(upper[2 * i + 1] - upper[2 * i]);
        const float bottom =
            static_cast<float>(lower[2 * i]) + ax[i] * static_cast<float>(lower[2 * i + 1] - lower[2 * i]);
        out[i] = top + ay[i] * (bottom - top);
      }
    }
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
  // interpolation per grid pixel serves them all, with the same bilinear weights everywhere.
  const int dense_side = 2 * h + 3;
  std::vector<float> dense(static_cast<size_t>(dense_side) * dense_side);
  const double x_start = anchor_px.x() - (h + 1);
  const double y_start = anchor_px.y() - (h + 1);
  const int x0 = static_cast<int>(x_start);
  const int y0 = static_cast<int>(y_start);
  const float ax = static_cast<float>(x_start - x0);
  const float ay = static_cast<float>(y_start - y0);
  for (int yy = 0; yy < dense_side; ++yy) {
    const unsigned char* __restrict r0 = image.ptr<unsigned char>(y0 + yy) + x0;
    const unsigned char* __restrict r1 = image.ptr<unsigned char>(y0 + yy + 1) + x0;
    float* __restrict out = &dense[static_cast<size_t>(yy) * dense_side];
    for (int xx = 0; xx < dense_side; ++xx) {
      const float top = static_cast<float>(r0[xx]) + ax * static_cast<float>(r0[xx + 1] - r0[xx]);
      const float bottom = static_cast<float>(r1[xx]) + ax * static_cast<float>(r1[xx + 1] - r1[xx]);
      out[xx] = top + ay * (bottom - top);
    }
  }
  const auto at = [&](int u, int v) { return dense[(v + h + 1) * dense_side + u + h + 1]; };

  const int side = 2 * radius + 1;
  const Eigen::Index n = side * side;
  values_.resize(n);
  steepest_.resize(6, n);
  Eigen::Index k = 0;
  for (int j = -radius; j <= radius; ++j) {
    for (int i = -radius; i <= radius; ++i, ++k) {
      const int u = i * stride;
      const int v = j * stride;
      const float gx = 0.5f * (at(u + 1, v) - at(u - 1, v));
      const float gy = 0.5f * (at(u, v + 1) - at(u, v - 1));
      // d(image point)/d(params) for W(u; p) = [(1+p0) u + p2 v + p4, p1 u + (1+p3) v + p5].
      steepest_.col(k) << gx * u, gy * u, gx * v, gy * v, gx, gy;
      values_[k] = at(u, v);
    }
  }
  values_.array() -= static_cast<float>(SumInDouble(values_.data(), n) / n);
  std_ = std::sqrt(DotInDouble(values_.data(), values_.data(), n) / n);
  if (std_ < kMinPatchStd) return false;
  // Sums of products in double: 21 contiguous dot products (the Hessian is symmetric).
  Eigen::Matrix<double, 6, 6> hessian;
  for (int a = 0; a < 6; ++a) {
    const float* sa = steepest_.row(a).data();
    for (int b = 0; b <= a; ++b) {
      hessian(a, b) = DotInDouble(sa, steepest_.row(b).data(), n);
      hessian(b, a) = hessian(a, b);
    }
    sd_dot_[a] = DotInDouble(sa, values_.data(), n);
  }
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
    SampleWarpedPatch(image, *warp, radius, stride, warped.data());
    // With gain g and mean m of the warped samples w, the residual is e = g (w - m) - t, so
    // sum(s e) = g sum(s (w - m)) - sum(s t) and sum(e^2) = 2 n var(t) - 2 g sum((w - m) t)
    // (t has zero mean). Centring w first keeps these float sums free of cancellation.
    const double mean = SumInDouble(warped.data(), n) / n;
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
