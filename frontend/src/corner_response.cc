#include "vio/frontend/corner_response.h"

#include <cmath>

#include <glog/logging.h>

namespace vio {
namespace {

/// Index of a border pixel under reflect-101 (... 2 1 | 0 1 2 ... n-1 | n-2 ...); |i| < n.
int Reflect101(int i, int n) {
  if (i < 0) return -i;
  if (i >= n) return 2 * n - 2 - i;
  return i;
}

}  // namespace

void MinEigenCornerResponse::Compute(const cv::Mat& image, int block_size, cv::Mat* response) {
  CHECK_EQ(image.type(), CV_8UC1);
  CHECK(image.cols >= 3 && image.rows >= 3 && block_size >= 3 && block_size % 2 == 1);
  const int w = image.cols;
  const int h = image.rows;
  const int r = block_size / 2;
  const size_t size = static_cast<size_t>(w) * h;
  xx_.resize(size);
  xy_.resize(size);
  yy_.resize(size);
  const float scale = 1.0f / (4.0f * block_size * 255.0f);
  // The loops below are written so that the compiler vectorizes them: plain strides, no
  // branches, and restrict pointers (the buffers never overlap).
  for (int y = 0; y < h; ++y) {
    const unsigned char* __restrict above = image.ptr<unsigned char>(Reflect101(y - 1, h));
    const unsigned char* __restrict row = image.ptr<unsigned char>(y);
    const unsigned char* __restrict below = image.ptr<unsigned char>(Reflect101(y + 1, h));
    float* __restrict pxx = &xx_[static_cast<size_t>(y) * w];
    float* __restrict pxy = &xy_[static_cast<size_t>(y) * w];
    float* __restrict pyy = &yy_[static_cast<size_t>(y) * w];
    for (int x = 1; x + 1 < w; ++x) {
      const float dx = scale * static_cast<float>((above[x + 1] - above[x - 1]) + 2 * (row[x + 1] - row[x - 1]) +
                                                  (below[x + 1] - below[x - 1]));
      const float dy = scale * static_cast<float>((below[x - 1] + 2 * below[x] + below[x + 1]) -
                                                  (above[x - 1] + 2 * above[x] + above[x + 1]));
      pxx[x] = dx * dx;
      pxy[x] = dx * dy;
      pyy[x] = dy * dy;
    }
    // Reflect-101 makes the horizontal derivative vanish in the first and last columns.
    for (const int x : {0, w - 1}) {
      const int n = x == 0 ? 1 : w - 2;
      const float dy = scale * static_cast<float>((below[n] + 2 * below[x] + below[n]) - (above[n] + 2 * above[x] + above[n]));
      pxx[x] = 0.0f;
      pxy[x] = 0.0f;
      pyy[x] = dy * dy;
    }
  }

  // Box sums: vertical into a row padded by r reflected columns on each side, then horizontal.
  const size_t padded = static_cast<size_t>(w + 2 * r);
  for (std::vector<float>* v : {&row_xx_, &row_xy_, &row_yy_}) v->resize(padded);
  for (std::vector<float>* v : {&sum_xx_, &sum_xy_, &sum_yy_}) v->resize(w);
  response->create(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y) {
    const std::vector<float>* products[] = {&xx_, &xy_, &yy_};
    std::vector<float>* columns[] = {&row_xx_, &row_xy_, &row_yy_};
    std::vector<float>* sums[] = {&sum_xx_, &sum_xy_, &sum_yy_};
    for (int c = 0; c < 3; ++c) {
      float* __restrict acc = columns[c]->data() + r;
      std::fill(acc, acc + w, 0.0f);
      for (int dy = -r; dy <= r; ++dy) {
        const float* __restrict src = products[c]->data() + static_cast<size_t>(Reflect101(y + dy, h)) * w;
        for (int x = 0; x < w; ++x) acc[x] += src[x];
      }
      for (int k = 1; k <= r; ++k) {
        acc[-k] = acc[k];
        acc[w - 1 + k] = acc[w - 1 - k];
      }
      float* __restrict sum = sums[c]->data();
      const float* __restrict first = columns[c]->data();
      std::fill(sum, sum + w, 0.0f);
      for (int d = 0; d < block_size; ++d) {
        for (int x = 0; x < w; ++x) sum[x] += first[x + d];
      }
    }
    const float* __restrict a = sum_xx_.data();
    const float* __restrict b = sum_xy_.data();
    const float* __restrict c = sum_yy_.data();
    float* __restrict out = response->ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      // Smaller eigenvalue of [a b; b c].
      const float half_trace = 0.5f * (a[x] + c[x]);
      const float half_diff = 0.5f * (a[x] - c[x]);
      out[x] = half_trace - std::sqrt(half_diff * half_diff + b[x] * b[x]);
    }
  }
}

}  // namespace vio
