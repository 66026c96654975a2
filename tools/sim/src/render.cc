#include "vio/sim/render.h"

#include <algorithm>
#include <cmath>

#include "texture.h"

namespace vio::sim {
namespace {

float AngleBetween(const float* a, const float* b) {
  const float dot = std::clamp(a[0] * b[0] + a[1] * b[1] + a[2] * b[2], -1.0f, 1.0f);
  return std::acos(dot);
}

/// The camera's pose and the box, in box coordinates (origin at the box's minimum corner: face
/// coordinates come out directly and float keeps sub-micrometre precision).
struct RowGeometry {
  float r[9];        ///< R_w_c, row-major
  float ox, oy, oz;  ///< camera centre
  float sx, sy, sz;  ///< box size
};

// The per-row loops take __restrict pointers (GCC, Clang and MSVC all support it): without them
// the compiler cannot prove the scratch rows distinct from the bearing table and does not vectorize.

/// Ray-box intersection of one image row: face index, face coordinates (a, b) and the pixel's
/// footprint on the wall (m).
void CastRow(const RowGeometry& g, int width, const float* __restrict bx, const float* __restrict by,
             const float* __restrict bz, const float* __restrict angle, int* __restrict face, float* __restrict fa,
             float* __restrict fb, float* __restrict footprint) {
  for (int u = 0; u < width; ++u) {
    const float dx = g.r[0] * bx[u] + g.r[1] * by[u] + g.r[2] * bz[u];
    const float dy = g.r[3] * bx[u] + g.r[4] * by[u] + g.r[5] * bz[u];
    const float dz = g.r[6] * bx[u] + g.r[7] * by[u] + g.r[8] * bz[u];
    // Distance to the wall hit along each axis; a zero component never wins.
    const float sdx = std::abs(dx) < 1e-9f ? 1e-9f : dx;
    const float sdy = std::abs(dy) < 1e-9f ? 1e-9f : dy;
    const float sdz = std::abs(dz) < 1e-9f ? 1e-9f : dz;
    const float tx = ((sdx > 0.0f ? g.sx : 0.0f) - g.ox) / sdx;
    const float ty = ((sdy > 0.0f ? g.sy : 0.0f) - g.oy) / sdy;
    const float tz = ((sdz > 0.0f ? g.sz : 0.0f) - g.oz) / sdz;
    const bool hit_z = (tz <= tx) & (tz <= ty);
    const bool hit_x = !hit_z & (tx <= ty);
    const float t = hit_z ? tz : (hit_x ? tx : ty);
    const float px = g.ox + t * dx, py = g.oy + t * dy, pz = g.oz + t * dz;
    // Face coordinates: floor/ceiling (x, y), x walls (y, z), y walls (x, z).
    fa[u] = hit_x ? py : px;
    fb[u] = hit_z ? py : pz;
    const float adx = std::abs(dx), ady = std::abs(dy), adz = std::abs(dz);
    const float cosine = hit_z ? adz : (hit_x ? adx : ady);
    const float normal_component = hit_z ? dz : (hit_x ? dx : dy);
    const int first_face = hit_z ? 0 : (hit_x ? 2 : 4);
    face[u] = first_face + (normal_component > 0.0f ? 1 : 0);
    footprint[u] = t * angle[u] / std::max(cosine, 0.1f);  // at most 10x stretch at grazing angles
  }
}

/// Adds texture level l, weighted, to `value`.
void ShadeRow(const internal::TextureParams& params, int l, int width, const int* __restrict face,
              const float* __restrict fa, const float* __restrict fb, const float* __restrict footprint,
              float* __restrict value) {
  const float weight = params.weight[l];
  for (int u = 0; u < width; ++u) {
    value[u] += weight * internal::LevelValue(params, l, face[u], fa[u], fb[u], footprint[u]);
  }
}

/// Grey values to bytes, rounded and saturated; invalid pixels (zero angle) black.
void StoreRow(int width, float offset, float scale, const float* __restrict value, const float* __restrict angle,
              uint8_t* __restrict row) {
  for (int u = 0; u < width; ++u) {
    const float clamped = std::min(std::max(offset + scale * value[u], 0.0f), 255.0f);
    row[u] = static_cast<uint8_t>(static_cast<int>(angle[u] > 0.0f ? clamped : 0.0f));
  }
}

}  // namespace

Status RenderOptions::Validate() const {
  if (!(pixel_noise_sigma >= 0.0) || !std::isfinite(pixel_noise_sigma)) {
    return Status::Error("render.pixel_noise_sigma: must be >= 0");
  }
  if (!(blur_sigma_px >= 0.0) || !std::isfinite(blur_sigma_px))
    return Status::Error("render.blur_sigma_px: must be >= 0");
  if (!(exposure_amplitude >= 0.0 && exposure_amplitude < 1.0)) {
    return Status::Error("render.exposure_amplitude: must be in [0, 1)");
  }
  if (!(exposure_period_s > 0.0) || !std::isfinite(exposure_period_s)) {
    return Status::Error("render.exposure_period_s: must be > 0");
  }
  return Status::Ok();
}

StatusOr<Renderer> Renderer::Create(const CameraCalibration& camera) {
  StatusOr<std::unique_ptr<CameraModel>> model = camera.MakeModel();
  if (!model.ok()) return Status::Error("camera " + camera.name + ": " + model.status().message());
  Renderer r;
  r.width_ = camera.width;
  r.height_ = camera.height;
  const size_t n = static_cast<size_t>(r.width_) * r.height_;
  r.bx_.assign(n, 0.0f);
  r.by_.assign(n, 0.0f);
  r.bz_.assign(n, 0.0f);
  r.pixel_angle_.assign(n, 0.0f);
  std::vector<float> xyz(3 * n, 0.0f);
  for (int v = 0; v < r.height_; ++v) {
    for (int u = 0; u < r.width_; ++u) {
      Eigen::Vector3d bearing;
      if (!(*model)->Unproject(Eigen::Vector2d(u, v), &bearing) || !bearing.allFinite()) continue;
      const size_t i = static_cast<size_t>(v) * r.width_ + u;
      bearing.normalize();
      for (int k = 0; k < 3; ++k) xyz[3 * i + k] = static_cast<float>(bearing[k]);
    }
  }
  // Pixel size: angle to the right (or left) neighbour and to the one below (or above).
  for (int v = 0; v < r.height_; ++v) {
    for (int u = 0; u < r.width_; ++u) {
      const size_t i = static_cast<size_t>(v) * r.width_ + u;
      const float* b = &xyz[3 * i];
      if (b[0] == 0.0f && b[1] == 0.0f && b[2] == 0.0f) continue;
      const size_t iu = u + 1 < r.width_ ? i + 1 : i - 1;
      const size_t iv = v + 1 < r.height_ ? i + r.width_ : i - r.width_;
      const float* bu = &xyz[3 * iu];
      const float* bv = &xyz[3 * iv];
      const bool valid_u = bu[0] != 0.0f || bu[1] != 0.0f || bu[2] != 0.0f;
      const bool valid_v = bv[0] != 0.0f || bv[1] != 0.0f || bv[2] != 0.0f;
      if (!valid_u && !valid_v) continue;
      const float au = valid_u ? AngleBetween(b, bu) : AngleBetween(b, bv);
      const float av = valid_v ? AngleBetween(b, bv) : au;
      r.bx_[i] = b[0];
      r.by_[i] = b[1];
      r.bz_[i] = b[2];
      r.pixel_angle_[i] = std::sqrt(au * av);
    }
  }
  return r;
}

double Renderer::valid_fraction() const {
  if (pixel_angle_.empty()) return 0.0;
  const auto valid = std::count_if(pixel_angle_.begin(), pixel_angle_.end(), [](float a) { return a > 0.0f; });
  return static_cast<double>(valid) / static_cast<double>(pixel_angle_.size());
}

void Renderer::Render(const Scene& scene, const Pose& T_w_c, cv::Mat* image, double gain) const {
  image->create(height_, width_, CV_8UC1);
  const internal::TextureParams params = internal::MakeTextureParams(scene);
  RowGeometry g;
  const Eigen::Matrix3d R = T_w_c.R();
  for (int i = 0; i < 9; ++i) g.r[i] = static_cast<float>(R(i / 3, i % 3));
  const Eigen::Vector3d box_min = scene.box().min();
  const Eigen::Vector3d o = T_w_c.p() - box_min;
  const Eigen::Vector3d size = scene.box().max() - box_min;
  g.ox = static_cast<float>(o.x()), g.oy = static_cast<float>(o.y()), g.oz = static_cast<float>(o.z());
  g.sx = static_cast<float>(size.x()), g.sy = static_cast<float>(size.y()), g.sz = static_cast<float>(size.z());
  const float scale = static_cast<float>(gain) * params.grey_range;
  const float offset = static_cast<float>(gain) * params.min_grey + 0.5f;  // + 0.5: rounding
  std::vector<float> fa(width_), fb(width_), footprint(width_), value(width_);
  std::vector<int> face(width_);
  for (int v = 0; v < height_; ++v) {
    const size_t base = static_cast<size_t>(v) * width_;
    CastRow(g, width_, &bx_[base], &by_[base], &bz_[base], &pixel_angle_[base], face.data(), fa.data(), fb.data(),
            footprint.data());
    std::fill(value.begin(), value.end(), 0.0f);
    for (int l = 0; l < params.levels; ++l) {
      ShadeRow(params, l, width_, face.data(), fa.data(), fb.data(), footprint.data(), value.data());
    }
    StoreRow(width_, offset, scale, value.data(), &pixel_angle_[base], image->ptr<uint8_t>(v));
  }
}

}  // namespace vio::sim
