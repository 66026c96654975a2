#pragma once
// The procedural wall texture, shared by Scene::Intensity and the renderer's inner loop so that both
// give identical values. Header-only and branch-light so the renderer's loop stays vectorizable.

#include <algorithm>
#include <cstdint>

#include "vio/sim/scene.h"

namespace vio::sim::internal {

constexpr int kMaxTextureLevels = 6;

/// Resolved texture parameters (see TextureOptions).
struct TextureParams {
  int levels = 3;
  float inv_cell[kMaxTextureLevels] = {};  ///< 1 / cell side, 1/m
  float weight[kMaxTextureLevels] = {};    ///< Normalized: sum over levels is 1.
  float min_grey = 20.0f;
  float grey_range = 215.0f;
  uint32_t seed = 0;
};

inline int FloorToInt(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i) ? 1 : 0);
}

/// Hash state of (seed, face, level): the part of a cell's hash shared by all its cells.
inline uint32_t LevelHashBase(uint32_t seed, int face, int level) {
  return seed ^ (static_cast<uint32_t>(face) * 0x9E3779B1u) ^ (static_cast<uint32_t>(level + 1) * 0x85EBCA77u);
}
/// Mixes cell column i into a level's hash base.
inline uint32_t HashColumn(uint32_t base, int i) {
  const uint32_t h = base ^ (static_cast<uint32_t>(i) * 0xC2B2AE3Du);
  return (h ^ (h >> 15)) * 0x2C1B3C6Du;
}
/// Grey value in [0, 1) of the cell in row j of a hashed column.
inline float CellValue(uint32_t column_hash, int j) {
  uint32_t h = column_hash ^ (static_cast<uint32_t>(j) * 0x27D4EB2Fu);
  h = (h ^ (h >> 13)) * 0x297A2D39u;
  h ^= h >> 16;
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

/// Level l of the texture at face coordinates (a, b) (m), box-filtered over a square of side
/// `footprint` (m), in [0, 1]. Exact box filter of the cell grid while the footprint is at most
/// half a cell, faded linearly to the level's mean (0.5) as it grows to a whole cell. Branch-free so
/// that loops over pixels vectorize.
inline float LevelValue(const TextureParams& p, int l, int face, float a, float b, float footprint) {
  const float w = std::max(footprint * p.inv_cell[l], 1e-4f);
  const float wc = std::min(w, 1.0f);
  const float lo_a = a * p.inv_cell[l] - 0.5f * wc;
  const float lo_b = b * p.inv_cell[l] - 0.5f * wc;
  const int i0 = FloorToInt(lo_a);
  const int j0 = FloorToInt(lo_b);
  // Fraction of the footprint inside the first cell along each axis.
  const float fa = std::min(1.0f, (static_cast<float>(i0 + 1) - lo_a) / wc);
  const float fb = std::min(1.0f, (static_cast<float>(j0 + 1) - lo_b) / wc);
  const uint32_t base = LevelHashBase(p.seed, face, l);
  const uint32_t c0 = HashColumn(base, i0);
  const uint32_t c1 = HashColumn(base, i0 + 1);
  const float v0 = fb * CellValue(c0, j0) + (1.0f - fb) * CellValue(c0, j0 + 1);
  const float v1 = fb * CellValue(c1, j0) + (1.0f - fb) * CellValue(c1, j0 + 1);
  const float filtered = fa * v0 + (1.0f - fa) * v1;
  const float fade = std::min(std::max(2.0f * w - 1.0f, 0.0f), 1.0f);
  return filtered + fade * (0.5f - filtered);
}

/// Texture grey level at face coordinates (a, b), box-filtered over `footprint` (m).
inline float TextureValue(const TextureParams& p, int face, float a, float b, float footprint) {
  float value = 0.0f;
  for (int l = 0; l < p.levels; ++l) value += p.weight[l] * LevelValue(p, l, face, a, b, footprint);
  return p.min_grey + p.grey_range * value;
}

/// The resolved parameters of a scene's texture.
TextureParams MakeTextureParams(const Scene& scene);

}  // namespace vio::sim::internal
