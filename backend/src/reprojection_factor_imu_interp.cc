#include "vio/backend/reprojection_factor_imu_interp.h"

#include <cmath>

#include "reprojection_transfer.h"
#include "vio/backend/pose_manifold.h"

namespace vio {
namespace {

// Depth below which a target point is treated as not projectable (m): the projection is singular.
constexpr double kMinTargetDepth = 1e-9;

backend_internal::BodyMotion MotionOf(const InterpolatedObservation& obs, double td) {
  backend_internal::BodyMotion motion;
  motion.angular_rate_b = obs.angular_rate_b;
  motion.velocity_b = obs.velocity_b;
  motion.shift = td - obs.td_ref;
  return motion;
}

}  // namespace

ReprojectionFactorImuInterp::ReprojectionFactorImuInterp(const InterpolatedObservation& host,
                                                         const InterpolatedObservation& target,
                                                         double sqrt_information)
    : host_(host), target_(target), sqrt_information_(sqrt_information) {}

bool ReprojectionFactorImuInterp::Evaluate(double const* const* parameters, double* residuals,
                                           double** jacobians) const {
  const double rho = parameters[3][0];
  const double td = parameters[4][0];
  const Eigen::Vector3d bearing_host(host_.uv.x(), host_.uv.y(), 1.0);
  const backend_internal::Transfer t = backend_internal::TransferPoint(
      parameters[0], parameters[1], parameters[2], bearing_host / rho, MotionOf(host_, td), MotionOf(target_, td),
      /*with_derivatives=*/jacobians != nullptr);
  if (!(std::abs(t.p_c_target.z()) > kMinTargetDepth)) return false;
  const backend_internal::Projection proj = backend_internal::Project(t.p_c_target);
  Eigen::Map<Eigen::Vector2d>{residuals} = sqrt_information_ * (proj.uv - target_.uv);
  if (jacobians == nullptr) return true;

  const Eigen::Matrix<double, 2, 3> d_point = sqrt_information_ * proj.d_point;
  backend_internal::WriteGeometryJacobians(d_point, t, parameters, bearing_host, rho, jacobians);
  if (jacobians[4] != nullptr) {
    Eigen::Map<Eigen::Vector2d>{jacobians[4]} = d_point * t.d_shift;
  }
  return true;
}

}  // namespace vio
