#include "vio/backend/reprojection_factor_feature_velocity.h"

#include <cmath>

#include "reprojection_transfer.h"
#include "vio/backend/pose_manifold.h"

namespace vio {
namespace {

// Depth below which a target point is treated as not projectable (m): the projection is singular.
constexpr double kMinTargetDepth = 1e-9;

Eigen::Vector2d ShiftedObservation(const VelocityObservation& obs, double td) {
  return obs.uv - (td - obs.td_ref) * obs.velocity;
}

}  // namespace

ReprojectionFactorFeatureVelocity::ReprojectionFactorFeatureVelocity(const VelocityObservation& host,
                                                                     const VelocityObservation& target,
                                                                     double sqrt_information)
    : host_(host), target_(target), sqrt_information_(sqrt_information) {}

bool ReprojectionFactorFeatureVelocity::Evaluate(double const* const* parameters, double* residuals,
                                                 double** jacobians) const {
  const double rho = parameters[3][0];
  const double td = parameters[4][0];
  const Eigen::Vector3d bearing_host = ShiftedObservation(host_, td).homogeneous();
  // No body motion: the poses stay at their state instants and the observations move instead.
  const backend_internal::BodyMotion still;
  const backend_internal::Transfer t = backend_internal::TransferPoint(
      parameters[0], parameters[1], parameters[2], bearing_host / rho, still, still, jacobians != nullptr);
  if (!(std::abs(t.p_c_target.z()) > kMinTargetDepth)) return false;
  const backend_internal::Projection proj = backend_internal::Project(t.p_c_target);
  Eigen::Map<Eigen::Vector2d>{residuals} = sqrt_information_ * (proj.uv - ShiftedObservation(target_, td));
  if (jacobians == nullptr) return true;

  const Eigen::Matrix<double, 2, 3> d_point = sqrt_information_ * proj.d_point;
  backend_internal::WriteGeometryJacobians(d_point, t, parameters, bearing_host, rho, jacobians);
  if (jacobians[4] != nullptr) {
    const Eigen::Vector3d d_bearing_dtd(-host_.velocity.x(), -host_.velocity.y(), 0.0);
    Eigen::Map<Eigen::Vector2d>{jacobians[4]} =
        d_point * t.d_point_host * (d_bearing_dtd / rho) + sqrt_information_ * target_.velocity;
  }
  return true;
}

}  // namespace vio
