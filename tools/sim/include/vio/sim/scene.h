#pragma once
// The simulated 3D scene: an axis-aligned box (a Vicon-like room or a larger hall) seen from inside,
// its six walls carrying a procedural, multi-scale, deterministic texture. The box is convex and the
// cameras are inside it, so every wall point in a camera's field of view is visible (no occlusion):
// feature-level and rendered modes agree exactly.
//
// Texture: on each face, coordinates (a, b) in metres along the face's axes. Level l (l = 0 is the
// coarsest) is a grid of square cells of side s_l = base_cell_m / level_ratio^l, each with a hashed
// grey value; the intensity is the weighted sum over levels. Every cell corner of every level is an
// X- or L-junction, i.e. a trackable corner. Lookups are box-filtered analytically over the pixel's
// footprint, so edges are anti-aliased and corners keep their sub-pixel position.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/status.h"

namespace vio::sim {

class Trajectory;

enum class SceneKind { kRoom, kHall };

/// "room" / "hall" (as written in scenario files).
const char* ToString(SceneKind kind);
StatusOr<SceneKind> SceneKindFromString(const std::string& name);

struct TextureOptions {
  /// Side of the coarsest cells in metres; <= 0 picks 1/16 of the box's shortest horizontal side,
  /// which suits viewing distances from about 0.5 m to the far wall.
  double base_cell_m = 0.0;
  int levels = 3;            ///< Number of superposed cell grids.
  double level_ratio = 3.0;  ///< Cell-size ratio between consecutive levels (> 1).
  double level_gain = 0.55;  ///< Weight of level l+1 relative to level l, in (0, 1].
  double min_grey = 20.0;    ///< Intensity range of the texture, 8-bit grey levels.
  double max_grey = 235.0;

  Status Validate() const;
};

/// The box encloses the trajectory's position bounds grown by `margin_m` on every side (with the
/// floor `floor_clearance_m` below the lowest position), then grown symmetrically to `min_size_m`.
struct SceneOptions {
  SceneKind kind = SceneKind::kRoom;
  /// <= 0 components take the kind's default: room 8 x 8 x 4 m, hall 30 x 30 x 10 m.
  Eigen::Vector3d min_size_m = Eigen::Vector3d::Zero();
  double margin_m = -1.0;          ///< < 0: room 2 m, hall 8 m.
  double floor_clearance_m = 1.5;  ///< Floor distance below the lowest body position.
  TextureOptions texture;

  Status Validate() const;
};

/// A face of the box. Points: p_w = origin + a * axis_a + b * axis_b, with (a, b) in
/// [0, size_a] x [0, size_b]; `normal` points into the box.
struct SceneFace {
  Eigen::Vector3d origin;
  Eigen::Vector3d axis_a;
  Eigen::Vector3d axis_b;
  Eigen::Vector3d normal;
  double size_a = 0.0;
  double size_b = 0.0;
};

class Scene {
 public:
  /// Face order: 0 floor (z min), 1 ceiling (z max), 2 x min, 3 x max, 4 y min, 5 y max.
  static constexpr int kNumFaces = 6;

  /// Box [box_min, box_max] (m, world frame); `seed` picks the cell grey values.
  static StatusOr<Scene> Create(const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max,
                                const TextureOptions& texture, uint64_t seed);
  /// Box fitted around `trajectory` as SceneOptions describes.
  static StatusOr<Scene> FitToTrajectory(const SceneOptions& options, const Trajectory& trajectory, uint64_t seed);

  const Eigen::AlignedBox3d& box() const { return box_; }
  const SceneFace& face(int index) const { return faces_[index]; }
  const TextureOptions& texture() const { return texture_; }
  /// Resolved side of the coarsest texture cells (m).
  double base_cell_m() const { return base_cell_m_; }
  uint64_t seed() const { return seed_; }

  /// First wall hit by the ray origin + s * direction, s > 0, `origin_w` inside the box.
  /// Returns false when the origin is outside the box or the direction is zero.
  bool Intersect(const Eigen::Vector3d& origin_w, const Eigen::Vector3d& direction_w, Eigen::Vector3d* point_w,
                 int* face = nullptr) const;

  /// Texture intensity (grey levels, [min_grey, max_grey]) at face coordinates (a, b), box-filtered
  /// over a square footprint of side `footprint_m` (0 = point sample).
  double Intensity(int face, double a, double b, double footprint_m) const;

  /// Face coordinates of a point on face `face`.
  Eigen::Vector2d FaceCoordinates(int face, const Eigen::Vector3d& p_w) const;
  Eigen::Vector3d FacePoint(int face, double a, double b) const;

 private:
  Scene() = default;

  Eigen::AlignedBox3d box_;
  SceneFace faces_[kNumFaces];
  TextureOptions texture_;
  double base_cell_m_ = 0.0;
  uint64_t seed_ = 0;
};

}  // namespace vio::sim
