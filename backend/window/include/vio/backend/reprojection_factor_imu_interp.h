#pragma once
// Time-offset-aware reprojection by IMU motion interpolation (Huang, Liu & Wan, eq. 20).
//
// A landmark is an inverse depth rho along the bearing [u_h, v_h, 1] of its host camera. Keyframe
// states are at IMU time t_cam + td_ref (td_ref: the offset used when the frame entered the
// window); the image was exposed at t_cam + td, so each body pose is moved over
// shift = td - td_ref at constant body rates (our td is the negative of Huang's t_d):
//   R' = R Exp(omega_b shift),   p' = p + R v_b shift.
// The rates omega_b (bias-corrected gyro) and v_b = R^T v_w (body-frame velocity) are constants of
// the factor, taken from the current estimate when it is built; holding the velocity in the body
// frame keeps the factor invariant to the yaw/position gauge.
//
// Parameter blocks: [0] host pose T_w_b (7)  [1] target pose T_w_b (7)  [2] extrinsic T_b_c (7)
//                   [3] inverse depth rho (1, 1/m)  [4] td (1, s)
// Residual (2): sqrt_information * (project(p_c_target) - obs_target), normalized image plane.
// `sqrt_information` = focal length / pixel sigma (1 / normalized-plane unit) makes the residual
// read in pixel sigmas. Evaluate fails (returns false) for a point at zero depth in the target.

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

namespace vio {
namespace backend_internal {
class CapturePoseCache;
}  // namespace backend_internal

/// Observation of a landmark in one keyframe and the constant motion used to shift it in time.
struct InterpolatedObservation {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();              ///< normalized image plane, undistorted
  Eigen::Vector3d angular_rate_b = Eigen::Vector3d::Zero();  ///< rad/s, in b, bias corrected
  Eigen::Vector3d velocity_b = Eigen::Vector3d::Zero();      ///< m/s, R_w_b^T v_w_b
  double td_ref = 0.0;                                       ///< s: the keyframe state is at IMU time t_cam + td_ref
};

class ReprojectionFactorImuInterp final : public ceres::SizedCostFunction<2, 7, 7, 7, 1, 1> {
 public:
  /// `host_capture` / `target_capture` (optional, not owned, must outlive the factor): the
  /// capture poses of the two states shared by every factor that sees them, filled once per
  /// evaluation point (estimator-internal); used only when they match the parameters exactly.
  ReprojectionFactorImuInterp(const InterpolatedObservation& host, const InterpolatedObservation& target,
                              double sqrt_information, const backend_internal::CapturePoseCache* host_capture = nullptr,
                              const backend_internal::CapturePoseCache* target_capture = nullptr);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  InterpolatedObservation host_;
  InterpolatedObservation target_;
  double sqrt_information_;
  const backend_internal::CapturePoseCache* host_capture_;
  const backend_internal::CapturePoseCache* target_capture_;
};

}  // namespace vio
