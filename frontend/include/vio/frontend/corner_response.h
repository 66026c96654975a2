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
  /// `image`: CV_8UC1, at least 3x3. `block_size`: odd, >= 3. `response` becomes CV_32FC1 of the
  /// image's size, scaled like OpenCV's (derivatives divided by 4 * block_size * 255).
  void Compute(const cv::Mat& image, int block_size, cv::Mat* response);

 private:
  // Sobel products dx^2, dx dy, dy^2 of every pixel; one row of their vertical block sums
  // (reflect-padded); that row's full block sums.
  std::vector<float> xx_, xy_, yy_;
  std::vector<float> row_xx_, row_xy_, row_yy_;
  std::vector<float> sum_xx_, sum_xy_, sum_yy_;
};

}  // namespace vio
