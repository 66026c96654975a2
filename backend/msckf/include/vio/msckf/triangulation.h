#pragma once
// Triangulation of one feature from its observations in known camera poses: a linear estimate
// from the bearings, then Gauss-Newton (Levenberg-damped) on the raw-pixel residuals over the
// anchored inverse depth (alpha, beta, rho) in the first observation's camera,
// p_anchor = [alpha, beta, 1] / rho, which stays well conditioned for distant points.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "vio/core/camera.h"
#include "vio/core/se3.h"

namespace vio::msckf {

struct TriangulationView {
  Pose T_w_c;
  const CameraModel* camera = nullptr;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

struct TriangulationOptions {
  int max_iterations = 10;
  double min_angle_deg = 0.5;
  double min_depth_m = 0.1;
  double max_depth_m = 60.0;
  double max_error_px = 10.0;
};

/// The world point, or nullopt when the views are too few (< 2), the rays too parallel, a depth
/// out of range or a reprojection error too large.
std::optional<Eigen::Vector3d> Triangulate(const std::vector<TriangulationView>& views,
                                           const TriangulationOptions& options);

}  // namespace vio::msckf
