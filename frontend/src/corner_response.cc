#include "vio/frontend/corner_response.h"

#include <algorithm>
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

/// Smaller eigenvalue of the symmetric matrix [a b; b c].
inline float SmallerEigenvalue(float a, float b, float c) {
  const float half_trace = 0.5f * (a + c);
  const float half_diff = 0.5f * (a - c);
  return half_trace - std::sqrt(half_diff * half_diff + b * b);
}

/// out[x] = a[x] + b[x] + c[x]; restrict parameters, so that the compiler vectorizes it.
void SumOfThree(const float* __restrict a, const float* __restrict b, const float* __restrict c, int w,
                float* __restrict out) {
  for (int x = 0; x < w; ++x) out[x] = a[x] + b[x] + c[x];
}

}  // namespace

// The loops below are written so that the compiler vectorizes them: plain strides, no branches,
// restrict pointers (the buffers never overlap), integer Sobel sums, and a sqrt built without
// errno (see CMakeLists.txt).

void MinEigenCornerResponse::ComputeProductRow(const cv::Mat& image, int y) {
  const int w = width_;
  const int h = image.rows;
  const unsigned char* __restrict above = image.ptr<unsigned char>(Reflect101(y - 1, h));
  const unsigned char* __restrict row = image.ptr<unsigned char>(y);
  const unsigned char* __restrict below = image.ptr<unsigned char>(Reflect101(y + 1, h));
  int* __restrict smooth = smooth_.data();
  int* __restrict diff = diff_.data();
  for (int x = 0; x < w; ++x) {
    smooth[x] = above[x] + 2 * row[x] + below[x];
    diff[x] = below[x] - above[x];
  }
  const size_t offset = static_cast<size_t>(y % ring_rows_) * w;
  float* __restrict pxx = ring_xx_.data() + offset;
  float* __restrict pxy = ring_xy_.data() + offset;
  float* __restrict pyy = ring_yy_.data() + offset;
  const float scale = scale_;
  for (int x = 1; x + 1 < w; ++x) {
    const float dx = scale * static_cast<float>(smooth[x + 1] - smooth[x - 1]);
    const float dy = scale * static_cast<float>(diff[x - 1] + 2 * diff[x] + diff[x + 1]);
    pxx[x] = dx * dx;
    pxy[x] = dx * dy;
    pyy[x] = dy * dy;
  }
  // Reflect-101 makes the horizontal derivative vanish in the first and last columns.
  for (const int x : {0, w - 1}) {
    const int n = x == 0 ? 1 : w - 2;
    const float dy = scale * static_cast<float>(2 * diff[n] + 2 * diff[x]);
    pxx[x] = 0.0f;
    pxy[x] = 0.0f;
    pyy[x] = dy * dy;
  }
}

const float* MinEigenCornerResponse::ProductRow(const std::vector<float>& ring, int y) const {
  return ring.data() + static_cast<size_t>(Reflect101(y, height_) % ring_rows_) * width_;
}

void MinEigenCornerResponse::SmallestEigenvalues(int y, int block_size, float* out) {
  const int w = width_;
  const int r = block_size / 2;
  const std::vector<float>* products[] = {&ring_xx_, &ring_xy_, &ring_yy_};
  std::vector<float>* columns[] = {&row_xx_, &row_xy_, &row_yy_};
  std::vector<float>* sums[] = {&sum_xx_, &sum_xy_, &sum_yy_};
  // Box sums: vertical into a row padded by r reflected columns on each side, then horizontal.
  // Each sum starts from its first term (not from zero plus it: the same value, one pass less).
  for (int c = 0; c < 3; ++c) {
    float* __restrict acc = columns[c]->data() + r;
    const float* __restrict top = ProductRow(*products[c], y - r);
    for (int x = 0; x < w; ++x) acc[x] = top[x];
    for (int dy = -r + 1; dy <= r; ++dy) {
      const float* __restrict src = ProductRow(*products[c], y + dy);
      for (int x = 0; x < w; ++x) acc[x] += src[x];
    }
    for (int k = 1; k <= r; ++k) {
      acc[-k] = acc[k];
      acc[w - 1 + k] = acc[w - 1 - k];
    }
    float* __restrict sum = sums[c]->data();
    const float* __restrict first = columns[c]->data();
    for (int x = 0; x < w; ++x) sum[x] = first[x];
    for (int d = 1; d < block_size; ++d) {
      for (int x = 0; x < w; ++x) sum[x] += first[x + d];
    }
  }
  const float* __restrict a = sum_xx_.data();
  const float* __restrict b = sum_xy_.data();
  const float* __restrict c = sum_yy_.data();
  for (int x = 0; x < w; ++x) out[x] = SmallerEigenvalue(a[x], b[x], c[x]);
}

void MinEigenCornerResponse::SmallestEigenvalues3(int y, float* out) {
  // The same sums in the same order as SmallestEigenvalues, with the three vertical terms and
  // the horizontal sum and eigenvalue each in one pass: a third of the memory traffic.
  const int w = width_;
  const float* xx0 = ProductRow(ring_xx_, y - 1);
  const float* xx1 = ProductRow(ring_xx_, y);
  const float* xx2 = ProductRow(ring_xx_, y + 1);
  const float* xy0 = ProductRow(ring_xy_, y - 1);
  const float* xy1 = ProductRow(ring_xy_, y);
  const float* xy2 = ProductRow(ring_xy_, y + 1);
  const float* yy0 = ProductRow(ring_yy_, y - 1);
  const float* yy1 = ProductRow(ring_yy_, y);
  const float* yy2 = ProductRow(ring_yy_, y + 1);
  float* vxx = row_xx_.data() + 1;
  float* vxy = row_xy_.data() + 1;
  float* vyy = row_yy_.data() + 1;
  SumOfThree(xx0, xx1, xx2, w, vxx);
  SumOfThree(xy0, xy1, xy2, w, vxy);
  SumOfThree(yy0, yy1, yy2, w, vyy);
  for (float* v : {vxx, vxy, vyy}) {
    v[-1] = v[1];
    v[w] = v[w - 2];
  }
  for (int x = 0; x < w; ++x) {
    const float a = vxx[x - 1] + vxx[x] + vxx[x + 1];
    const float b = vxy[x - 1] + vxy[x] + vxy[x + 1];
    const float c = vyy[x - 1] + vyy[x] + vyy[x + 1];
    out[x] = SmallerEigenvalue(a, b, c);
  }
}

void MinEigenCornerResponse::Compute(const cv::Mat& image, int block_size, cv::Mat* response) {
  CHECK_EQ(image.type(), CV_8UC1);
  CHECK(image.cols >= 3 && image.rows >= 3 && block_size >= 3 && block_size % 2 == 1);
  const int w = image.cols;
  const int h = image.rows;
  const int r = block_size / 2;
  CHECK(r < w && r < h) << "block_size " << block_size << " too large for a " << w << "x" << h << " image";
  width_ = w;
  height_ = h;
  ring_rows_ = block_size;
  scale_ = 1.0f / (4.0f * block_size * 255.0f);
  smooth_.resize(w);
  diff_.resize(w);
  const size_t ring = static_cast<size_t>(block_size) * w;
  for (std::vector<float>* v : {&ring_xx_, &ring_xy_, &ring_yy_}) v->resize(ring);
  const size_t padded = static_cast<size_t>(w) + 2 * static_cast<size_t>(r);
  for (std::vector<float>* v : {&row_xx_, &row_xy_, &row_yy_}) v->resize(padded);
  for (std::vector<float>* v : {&sum_xx_, &sum_xy_, &sum_yy_}) v->resize(w);
  response->create(h, w, CV_32FC1);

  // Output row y needs the products of rows y - r .. y + r (reflected), which all lie in
  // [max(0, y - r), min(h - 1, y + r)]: block_size consecutive rows, distinct ring slots.
  int computed = 0;  // rows [0, computed) have had their products taken
  for (int y = 0; y < h; ++y) {
    for (; computed <= std::min(h - 1, y + r); ++computed) ComputeProductRow(image, computed);
    if (block_size == 3) {
      SmallestEigenvalues3(y, response->ptr<float>(y));
    } else {
      SmallestEigenvalues(y, block_size, response->ptr<float>(y));
    }
  }
}

}  // namespace vio
