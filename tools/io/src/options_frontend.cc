#include "vio/io/options_frontend.h"

#include "options_table.h"

namespace vio::io {
namespace {

/// One table drives reading and writing so the two cannot drift apart.
template <typename Visitor>
void VisitFields(FrontendOptions* o, Visitor&& visit) {
  visit("max_features", &o->max_features);
  visit("min_distance_px", &o->min_distance_px);
  visit("grid_cols", &o->grid_cols);
  visit("grid_rows", &o->grid_rows);
  visit("quality_level", &o->quality_level);
  visit("corner_block_size", &o->corner_block_size);
  visit("detection_level", &o->detection_level);
  visit("border_px", &o->border_px);
  visit("subpixel_refinement", &o->subpixel_refinement);
  visit("pyramid_levels", &o->pyramid_levels);
  visit("window_size_px", &o->window_size_px);
  visit("max_iterations", &o->max_iterations);
  visit("convergence_eps_px", &o->convergence_eps_px);
  visit("fb_threshold_px", &o->fb_threshold_px);
  visit("use_rotation_prediction", &o->use_rotation_prediction);
  visit("affine_refinement", &o->affine_refinement);
  visit("affine_half_window_px", &o->affine_half_window_px);
  visit("affine_patch_stride_px", &o->affine_patch_stride_px);
  visit("affine_max_distortion", &o->affine_max_distortion);
  visit("affine_max_residual", &o->affine_max_residual);
  visit("ransac_enabled", &o->ransac_enabled);
  visit("ransac_threshold_px", &o->ransac_threshold_px);
  visit("ransac_confidence", &o->ransac_confidence);
  visit("clahe_enabled", &o->clahe_enabled);
  visit("clahe_clip_limit", &o->clahe_clip_limit);
  visit("clahe_tiles", &o->clahe_tiles);
  visit("max_frame_gap_s", &o->max_frame_gap_s);
}

}  // namespace

Status ReadFrontendOptions(const YamlReader& reader, FrontendOptions* options) {
  return ReadFieldTable(
      reader, [](auto* o, auto&& visit) { VisitFields(o, visit); }, options);
}

YAML::Node FrontendOptionsToYaml(const FrontendOptions& options) {
  return FieldTableToYaml([](auto* o, auto&& visit) { VisitFields(o, visit); }, options);
}

}  // namespace vio::io
