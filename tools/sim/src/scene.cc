#include "vio/sim/scene.h"

#include <cmath>
#include <limits>

#include "texture.h"
#include "vio/sim/trajectory.h"

namespace vio::sim {
namespace {

constexpr int kFloor = 0, kCeiling = 1, kXMin = 2, kXMax = 3, kYMin = 4, kYMax = 5;

/// Face axes: floor/ceiling use (x, y), x walls (y, z), y walls (x, z); coordinates are measured
/// from the box's minimum corner so that the texture does not depend on which wall is which side.
void FaceAxes(int face, int* axis_a, int* axis_b, int* axis_n) {
  switch (face) {
    case kFloor:
    case kCeiling: *axis_a = 0, *axis_b = 1, *axis_n = 2; return;
    case kXMin:
    case kXMax: *axis_a = 1, *axis_b = 2, *axis_n = 0; return;
    default: *axis_a = 0, *axis_b = 2, *axis_n = 1; return;
  }
}

Eigen::Vector3d DefaultMinSize(SceneKind kind) {
  return kind == SceneKind::kRoom ? Eigen::Vector3d(8.0, 8.0, 4.0) : Eigen::Vector3d(30.0, 30.0, 10.0);
}
double DefaultMargin(SceneKind kind) { return kind == SceneKind::kRoom ? 2.0 : 8.0; }

}  // namespace

const char* ToString(SceneKind kind) { return kind == SceneKind::kRoom ? "room" : "hall"; }

StatusOr<SceneKind> SceneKindFromString(const std::string& name) {
  if (name == "room") return SceneKind::kRoom;
  if (name == "hall") return SceneKind::kHall;
  return Status::Error("unknown scene kind '" + name + "' (expected room or hall)");
}

Status TextureOptions::Validate() const {
  if (!std::isfinite(base_cell_m)) return Status::Error("texture.base_cell_m: must be finite");
  if (levels < 1 || levels > internal::kMaxTextureLevels) {
    return Status::Error("texture.levels: must be in [1, " + std::to_string(internal::kMaxTextureLevels) + "]");
  }
  if (!(level_ratio > 1.0) || !std::isfinite(level_ratio)) return Status::Error("texture.level_ratio: must be > 1");
  if (!(level_gain > 0.0 && level_gain <= 1.0)) return Status::Error("texture.level_gain: must be in (0, 1]");
  if (!(min_grey >= 0.0 && max_grey <= 255.0 && min_grey < max_grey)) {
    return Status::Error("texture.min_grey/max_grey: need 0 <= min_grey < max_grey <= 255");
  }
  return Status::Ok();
}

Status SceneOptions::Validate() const {
  if (!min_size_m.allFinite()) return Status::Error("scene.min_size_m: must be finite");
  if (!std::isfinite(margin_m)) return Status::Error("scene.margin_m: must be finite");
  if (!std::isfinite(floor_clearance_m) || floor_clearance_m <= 0.0) {
    return Status::Error("scene.floor_clearance_m: must be > 0");
  }
  return texture.Validate();
}

StatusOr<Scene> Scene::Create(const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max,
                              const TextureOptions& texture, uint64_t seed) {
  if (Status s = texture.Validate(); !s.ok()) return s;
  if (!box_min.allFinite() || !box_max.allFinite() || !(box_min.array() < box_max.array()).all()) {
    return Status::Error("scene: box_min must be below box_max on every axis");
  }
  Scene scene;
  scene.box_ = Eigen::AlignedBox3d(box_min, box_max);
  scene.texture_ = texture;
  scene.seed_ = seed;
  const Eigen::Vector3d size = box_max - box_min;
  scene.base_cell_m_ = texture.base_cell_m > 0.0 ? texture.base_cell_m : std::min(size.x(), size.y()) / 16.0;
  for (int f = 0; f < kNumFaces; ++f) {
    int ia, ib, in;
    FaceAxes(f, &ia, &ib, &in);
    SceneFace& face = scene.faces_[f];
    const bool at_max = (f % 2) == 1;
    face.origin = box_min;
    if (at_max) face.origin[in] = box_max[in];
    face.axis_a = Eigen::Vector3d::Unit(ia);
    face.axis_b = Eigen::Vector3d::Unit(ib);
    face.normal = (at_max ? -1.0 : 1.0) * Eigen::Vector3d::Unit(in);
    face.size_a = size[ia];
    face.size_b = size[ib];
  }
  return scene;
}

StatusOr<Scene> Scene::FitToTrajectory(const SceneOptions& options, const Trajectory& trajectory, uint64_t seed) {
  if (Status s = options.Validate(); !s.ok()) return s;
  const Eigen::AlignedBox3d bounds = PositionBounds(trajectory);
  const double margin = options.margin_m >= 0.0 ? options.margin_m : DefaultMargin(options.kind);
  Eigen::Vector3d min_size = options.min_size_m;
  const Eigen::Vector3d defaults = DefaultMinSize(options.kind);
  for (int i = 0; i < 3; ++i) {
    if (min_size[i] <= 0.0) min_size[i] = defaults[i];
  }
  Eigen::Vector3d lo = bounds.min().array() - margin;
  Eigen::Vector3d hi = bounds.max().array() + margin;
  lo.z() = bounds.min().z() - options.floor_clearance_m;
  for (int i = 0; i < 3; ++i) {
    const double missing = min_size[i] - (hi[i] - lo[i]);
    if (missing <= 0.0) continue;
    if (i == 2) {
      hi[i] += missing;  // The floor stays where the clearance put it.
    } else {
      lo[i] -= 0.5 * missing;
      hi[i] += 0.5 * missing;
    }
  }
  return Create(lo, hi, options.texture, seed);
}

bool Scene::Intersect(const Eigen::Vector3d& origin_w, const Eigen::Vector3d& direction_w, Eigen::Vector3d* point_w,
                      int* face) const {
  if (!box_.contains(origin_w) || !(direction_w.squaredNorm() > 0.0)) return false;
  double best = std::numeric_limits<double>::infinity();
  int best_face = -1;
  for (int axis = 0; axis < 3; ++axis) {
    const double d = direction_w[axis];
    if (d == 0.0) continue;
    const double bound = d > 0.0 ? box_.max()[axis] : box_.min()[axis];
    const double s = (bound - origin_w[axis]) / d;
    if (s < best) {
      best = s;
      const int base = axis == 2 ? kFloor : (axis == 0 ? kXMin : kYMin);
      best_face = base + (d > 0.0 ? 1 : 0);
    }
  }
  *point_w = origin_w + best * direction_w;
  if (face != nullptr) *face = best_face;
  return true;
}

double Scene::Intensity(int face, double a, double b, double footprint_m) const {
  CHECK(face >= 0 && face < kNumFaces) << "face " << face;
  return internal::TextureValue(internal::MakeTextureParams(*this), face, static_cast<float>(a), static_cast<float>(b),
                                static_cast<float>(footprint_m));
}

Eigen::Vector2d Scene::FaceCoordinates(int face, const Eigen::Vector3d& p_w) const {
  const SceneFace& f = faces_[face];
  return Eigen::Vector2d((p_w - f.origin).dot(f.axis_a), (p_w - f.origin).dot(f.axis_b));
}

Eigen::Vector3d Scene::FacePoint(int face, double a, double b) const {
  const SceneFace& f = faces_[face];
  return f.origin + a * f.axis_a + b * f.axis_b;
}

namespace internal {

TextureParams MakeTextureParams(const Scene& scene) {
  const TextureOptions& t = scene.texture();
  TextureParams p;
  p.levels = t.levels;
  double cell = scene.base_cell_m();
  double weight = 1.0, total = 0.0;
  for (int l = 0; l < t.levels; ++l) {
    p.inv_cell[l] = static_cast<float>(1.0 / cell);
    p.weight[l] = static_cast<float>(weight);
    total += weight;
    cell /= t.level_ratio;
    weight *= t.level_gain;
  }
  for (int l = 0; l < t.levels; ++l) p.weight[l] = static_cast<float>(p.weight[l] / total);
  p.min_grey = static_cast<float>(t.min_grey);
  p.grey_range = static_cast<float>(t.max_grey - t.min_grey);
  p.seed = static_cast<uint32_t>(scene.seed() ^ (scene.seed() >> 32));
  return p;
}

}  // namespace internal
}  // namespace vio::sim
