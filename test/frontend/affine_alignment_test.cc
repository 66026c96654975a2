// AlignAffine recovers a known affine warp of a synthetic texture, including a gain/bias change,
// and refuses patches that cannot constrain it.

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vio/frontend/affine_alignment.h"

namespace vio {
namespace {

/// Smooth, non-periodic texture (sum of blurred random blobs) so every warp parameter is observable.
cv::Mat Texture(int width, int height) {
  cv::Mat noise(height, width, CV_32FC1);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 2.5);
  cv::normalize(smooth, smooth, 20.0, 230.0, cv::NORM_MINMAX);
  cv::Mat image;
  smooth.convertTo(image, CV_8UC1);
  return image;
}

/// image_b(x) = gain * image_a(A^-1 (x - c_b) + c_a) + bias: the point c_a of a lands on c_b.
cv::Mat Warp(const cv::Mat& a, const Eigen::Matrix2d& A, const Eigen::Vector2d& c_a, const Eigen::Vector2d& c_b,
             double gain, double bias) {
  const Eigen::Vector2d t = c_b - A * c_a;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << A(0, 0), A(0, 1), t.x(), A(1, 0), A(1, 1), t.y());
  cv::Mat b;
  cv::warpAffine(a, b, M, a.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT_101);
  b.convertTo(b, CV_8UC1, gain, bias);
  return b;
}

TEST(AffineAlignment, RecoversScaleRotationAndShift) {
  const cv::Mat a = Texture(200, 160);
  const Eigen::Vector2d anchor(97.3, 81.6);
  AffineTemplate reference;
  ASSERT_TRUE(reference.Build(a, anchor, 9, 1));

  const double angle = 0.15;
  const double scale = 1.12;
  Eigen::Matrix2d A;
  A << scale * std::cos(angle), -scale * std::sin(angle), scale * std::sin(angle), scale * std::cos(angle);
  A(0, 1) += 0.04;  // some shear as well
  const Eigen::Vector2d truth(103.8, 77.1);
  const cv::Mat b = Warp(a, A, anchor, truth, 0.8, 25.0);

  AffineWarp warp;
  warp.centre = truth + Eigen::Vector2d(0.6, -0.5);  // a KLT-like start, shape unknown
  const AffineAlignmentResult result = AlignAffine(reference, b, {30, 0.001}, &warp);
  ASSERT_TRUE(result.converged);
  EXPECT_LT((warp.centre - truth).norm(), 0.03);
  EXPECT_LT((warp.A - A).norm(), 0.02);
  EXPECT_LT(result.residual_ratio, 0.1);
  EXPECT_GT(AffineDistortion(warp), 0.2);
}

TEST(AffineAlignment, LargestPatchSpanningSeveralSampleRuns) {
  // A 65-sample side (half window 32, stride 1) is sampled in more than one run per row.
  const cv::Mat a = Texture(240, 220);
  const Eigen::Vector2d anchor(118.4, 109.7);
  AffineTemplate reference;
  ASSERT_TRUE(reference.Build(a, anchor, 32, 1));
  Eigen::Matrix2d A;
  A << 1.05, 0.03, -0.02, 0.97;
  const Eigen::Vector2d truth(121.2, 107.9);
  const cv::Mat b = Warp(a, A, anchor, truth, 1.1, -10.0);
  AffineWarp warp;
  warp.centre = truth + Eigen::Vector2d(-0.4, 0.5);
  const AffineAlignmentResult result = AlignAffine(reference, b, {30, 0.001}, &warp);
  ASSERT_TRUE(result.converged);
  EXPECT_LT((warp.centre - truth).norm(), 0.03);
  EXPECT_LT((warp.A - A).norm(), 0.01);
  EXPECT_LT(result.residual_ratio, 0.1);
}

TEST(AffineAlignment, UnrelatedTextureHasLargeResidual) {
  const cv::Mat a = Texture(200, 160);
  AffineTemplate reference;
  ASSERT_TRUE(reference.Build(a, Eigen::Vector2d(60.0, 60.0), 9, 1));
  const cv::Mat other = Texture(200, 160).t();  // different content at the same place
  cv::Mat b;
  cv::resize(other, b, a.size());
  AffineWarp warp;
  warp.centre = Eigen::Vector2d(140.0, 100.0);
  const AffineAlignmentResult result = AlignAffine(reference, b, {30, 0.01}, &warp);
  EXPECT_TRUE(!result.converged || result.residual_ratio > 0.5);
}

TEST(AffineAlignment, RejectsFlatPatchesAndPatchesOutsideTheImage) {
  const cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(128));
  AffineTemplate reference;
  EXPECT_FALSE(reference.Build(flat, Eigen::Vector2d(50.0, 50.0), 9, 1));
  EXPECT_FALSE(reference.valid());
  const cv::Mat a = Texture(100, 100);
  EXPECT_FALSE(reference.Build(a, Eigen::Vector2d(5.0, 50.0), 9, 1));
  EXPECT_FALSE(reference.Build(a, Eigen::Vector2d(50.0, 95.0), 9, 1));
  EXPECT_TRUE(reference.Build(a, Eigen::Vector2d(50.0, 50.0), 9, 2));

  // A warp that leaves the image stops the alignment without reading outside it.
  AffineWarp warp;
  warp.centre = Eigen::Vector2d(3.0, 50.0);
  EXPECT_FALSE(AlignAffine(reference, a, {30, 0.01}, &warp).converged);
}

}  // namespace
}  // namespace vio
