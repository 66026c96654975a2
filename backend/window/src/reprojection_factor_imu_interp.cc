#include "vio/backend/reprojection_factor_imu_interp.h"

#include <cmath>

#include "reprojection_transfer.h"
#include "vio/backend/pose_manifold.h"

namespace vio {
namespace {

// Depth below which a target point is treated as not projectable (m): the projection is singular.
constexpr double kMinTargetDepth = 1e-9;

// The cached capture pose when it matches, else one computed into `scratch`.
const backend_internal::CapturePose& CaptureOf(const backend_internal::CapturePoseCache* cache, const double* pose,
                                               const backend_internal::BodyMotion& motion,
                                               backend_internal::CapturePose* scratch) {
  if (cache != nullptr) {
    if (const backend_internal::CapturePose* cached = cache->Find(pose, motion)) return *cached;
  }
  *scratch = backend_internal::MoveToCapture(pose, motion);
  return *scratch;
}

}  // namespace

ReprojectionFactorImuInterp::ReprojectionFactorImuInterp(const InterpolatedObservation& host,
                                                         const InterpolatedObservation& target, double sqrt_information,
                                                         const backend_internal::CapturePoseCache* host_capture,
                                                         const backend_internal::CapturePoseCache* target_capture)
    : host_(host),
      target_(target),
      sqrt_information_(sqrt_information),
      host_capture_(host_capture),
      target_capture_(target_capture) {}

bool ReprojectionFactorImuInterp::Evaluate(double const* const* parameters, double* residuals,
                                           double** jacobians) const {
  const double rho = parameters[3][0];
  const double td = parameters[4][0];
  const Eigen::Vector3d bearing_host(host_.uv.x(), host_.uv.y(), 1.0);
  const backend_internal::BodyMotion host_motion = backend_internal::MotionOf(host_, td);
  const backend_internal::BodyMotion target_motion = backend_internal::MotionOf(target_, td);
  backend_internal::CapturePose host_scratch;
  backend_internal::CapturePose target_scratch;
  const backend_internal::Transfer t = backend_internal::TransferPoint(
      CaptureOf(host_capture_, parameters[0], host_motion, &host_scratch),
      CaptureOf(target_capture_, parameters[1], target_motion, &target_scratch), parameters[2], bearing_host / rho);
  if (!(std::abs(t.p_c_target.z()) > kMinTargetDepth)) return false;
  const backend_internal::Projection proj = backend_internal::Project(t.p_c_target);
  Eigen::Map<Eigen::Vector2d>{residuals} = sqrt_information_ * (proj.uv - target_.uv);
  // Ceres evaluates each trial step without Jacobians: most of the cost is then skipped.
  if (jacobians == nullptr) return true;

  const backend_internal::TransferJacobians d =
      backend_internal::DifferentiateTransfer(sqrt_information_ * proj.d_point, t, host_motion, target_motion);
  backend_internal::WriteGeometryJacobians(d, parameters, bearing_host, rho, jacobians);
  if (jacobians[4] != nullptr) Eigen::Map<Eigen::Vector2d>{jacobians[4]} = d.shift;
  return true;
}

}  // namespace vio
