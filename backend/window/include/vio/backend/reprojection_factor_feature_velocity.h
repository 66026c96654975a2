#pragma once
// Time-offset-aware reprojection by feature velocity on the image plane (Qin & Shen, VINS-Mono).
//
// Keyframe states are at IMU time t_cam + td_ref; the image was exposed at t_cam + td. Instead of
// moving the body, each observation is moved along its measured image-plane velocity to the state
// instant: uv(td) = uv - (td - td_ref) * velocity.
//
// A landmark is an inverse depth rho along [uv_host(td), 1] in its host camera.
// Parameter blocks: [0] host pose T_w_b (7)  [1] target pose T_w_b (7)  [2] extrinsic T_b_c (7)
//                   [3] inverse depth rho (1, 1/m)  [4] td (1, s)
// Residual (2): sqrt_information * (project(p_c_target) - uv_target(td)), normalized image plane;
// `sqrt_information` = focal length / pixel sigma. Evaluate returns false for a point at zero
// depth in the target camera.

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

namespace vio {

/// Observation of a landmark in one keyframe with its tracked image-plane velocity.
struct VelocityObservation {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();        ///< normalized image plane, undistorted
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< d uv / dt (normalized-plane units / s)
  double td_ref = 0.0;                                 ///< s: the keyframe state is at IMU time t_cam + td_ref
};

class ReprojectionFactorFeatureVelocity final : public ceres::SizedCostFunction<2, 7, 7, 7, 1, 1> {
 public:
  ReprojectionFactorFeatureVelocity(const VelocityObservation& host, const VelocityObservation& target,
                                    double sqrt_information);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  VelocityObservation host_;
  VelocityObservation target_;
  double sqrt_information_;
};

}  // namespace vio
