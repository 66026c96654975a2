#pragma once
// Shi-Tomasi corner response: the smaller eigenvalue of the structure tensor of 3x3 Sobel
// derivatives summed over a block x block window, borders reflected (OpenCV's BORDER_REFLECT_101).
// The same quantity as cv::cornerMinEigenVal(image, response, block_size, 3), computed in one
// single-threaded pass over reused buffers: on 640x640 frames that OpenCV call (a Sobel, a
// three-channel box filter and the eigenvalues, each through its own temporary image) was a sixth
// of the frontend's time.

#include <vector>

#include <opencv2/core.hpp>

namespace vio {

class MinEigenCornerResponse {
 public:
  /// `image`: CV_8UC1, at least 3x3 and larger than block_size / 2 in both directions.
  /// `block_size`: odd, >= 3. `response` becomes CV_32FC1 of the image's size, scaled like
  /// OpenCV's (derivatives divided by 4 * block_size * 255).
  void Compute(const cv::Mat& image, int block_size, cv::Mat* response);

 private:
  /// Sobel products dx^2, dx dy, dy^2 of image row `y` into ring slot y % (block_size).
  void ComputeProductRow(const cv::Mat& image, int y);
  /// Products of image row y (reflected) in `ring`.
  const float* ProductRow(const std::vector<float>& ring, int y) const;
  /// Output row y from the ring: block sums and their smaller eigenvalues.
  void SmallestEigenvalues(int y, int block_size, float* out);
  /// The same for block_size 3 (the default), in fewer passes.
  void SmallestEigenvalues3(int y, float* out);

  int width_ = 0;
  int height_ = 0;
  int ring_rows_ = 0;
  float scale_ = 1.0f;
  // Per image row: vertical [1 2 1] smoothing and [-1 0 1] difference (exact integers), from which
  // both Sobel derivatives follow with horizontal passes.
  std::vector<int> smooth_, diff_;
  // Ring of the products of the last block_size rows (a row of the output needs exactly those), so
  // the working set stays in cache instead of streaming three full-image float buffers.
  std::vector<float> ring_xx_, ring_xy_, ring_yy_;
  // One row of vertical block sums (reflect-padded by block_size / 2 columns each side) and that
  // row's full block sums.
  std::vector<float> row_xx_, row_xy_, row_yy_;
  std::vector<float> sum_xx_, sum_xy_, sum_yy_;
};

}  // namespace vio
