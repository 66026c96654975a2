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
  const backend_internal::CapturePose host = backend_internal::MoveToCapture(parameters[0], still);
  const backend_internal::CapturePose target = backend_internal::MoveToCapture(parameters[1], still);
  const backend_internal::Transfer t = backend_internal::TransferPoint(host, target, parameters[2], bearing_host / rho);
  if (!(std::abs(t.p_c_target.z()) > kMinTargetDepth)) return false;
  const backend_internal::Projection proj = backend_internal::Project(t.p_c_target);
  Eigen::Map<Eigen::Vector2d>{residuals} = sqrt_information_ * (proj.uv - ShiftedObservation(target_, td));
  if (jacobians == nullptr) return true;

  const backend_internal::TransferJacobians d =
      backend_internal::DifferentiateTransfer(sqrt_information_ * proj.d_point, t, still, still);
  backend_internal::WriteGeometryJacobians(d, parameters, bearing_host, rho, jacobians);
  if (jacobians[4] != nullptr) {
    const Eigen::Vector3d d_bearing_dtd(-host_.velocity.x(), -host_.velocity.y(), 0.0);
    Eigen::Map<Eigen::Vector2d>{jacobians[4]} =
        d.point_host * (d_bearing_dtd / rho) + sqrt_information_ * target_.velocity;
  }
  return true;
}

}  // namespace vio
