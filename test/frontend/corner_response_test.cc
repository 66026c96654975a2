// MinEigenCornerResponse computes what cv::cornerMinEigenVal does (Sobel 3x3, reflect-101
// borders), so replacing the OpenCV call leaves detection unchanged.

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vio/frontend/corner_response.h"

namespace vio {
namespace {

cv::Mat Texture(int width, int height, int seed) {
  cv::Mat noise(height, width, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 1.5);
  cv::rectangle(smooth, cv::Rect(width / 4, height / 3, width / 3, height / 4), cv::Scalar(250), cv::FILLED);
  return smooth;
}

void ExpectMatchesOpenCv(const cv::Mat& image, int block_size) {
  cv::Mat expected;
  cv::cornerMinEigenVal(image, expected, block_size, 3);
  MinEigenCornerResponse response;
  cv::Mat actual;
  response.Compute(image, block_size, &actual);
  ASSERT_EQ(actual.type(), CV_32FC1);
  ASSERT_EQ(actual.size(), expected.size());
  double max_response = 0.0;
  cv::minMaxLoc(expected, nullptr, &max_response);
  ASSERT_GT(max_response, 0.0);
  // Float sums in another order: equal to a few ulps of the strongest response.
  EXPECT_LT(cv::norm(actual, expected, cv::NORM_INF), 1e-5 * max_response)
      << "block " << block_size << ", image " << image.cols << "x" << image.rows;
}

TEST(MinEigenCornerResponse, MatchesOpenCvIncludingBorders) {
  ExpectMatchesOpenCv(Texture(97, 61, 3), 3);
  ExpectMatchesOpenCv(Texture(320, 320, 4), 3);
  ExpectMatchesOpenCv(Texture(64, 48, 5), 5);
  ExpectMatchesOpenCv(Texture(3, 3, 6), 3);
}

TEST(MinEigenCornerResponse, FlatImageHasNoCorners) {
  const cv::Mat flat(40, 50, CV_8UC1, cv::Scalar(90));
  MinEigenCornerResponse response;
  cv::Mat out;
  response.Compute(flat, 3, &out);
  EXPECT_EQ(cv::countNonZero(out), 0);
}

}  // namespace
}  // namespace vio
