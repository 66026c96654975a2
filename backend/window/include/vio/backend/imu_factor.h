#pragma once
// IMU preintegration factor between keyframes i and j (Forster et al., TRO 2017).
//
// Parameter blocks (layouts in parameter_blocks.h):
//   [0] pose_i (7)  [1] speed_bias_i (9)  [2] pose_j (7)  [3] speed_bias_j (9)
// Residual (15), before whitening, with deltas corrected to first order for (bg_i, ba_i):
//   r_theta = Log(dR(bg_i)^T R_i^T R_j)                                  (rad)
//   r_v     = R_i^T (v_j - v_i - g dt) - dv(bg_i, ba_i)                    (m/s)
//   r_p     = R_i^T (p_j - p_i - v_i dt - g dt^2 / 2) - dp(bg_i, ba_i)     (m)
//   r_bg    = bg_j - bg_i,  r_ba = ba_j - ba_i                             (bias random walk)
// whitened by S with S^T S = Sigma^-1, Sigma the preintegrated 15x15 covariance (which holds the
// random-walk variance of the biases over the interval in its last two blocks).

#include <memory>

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "vio/core/imu.h"
#include "vio/core/preintegration.h"

namespace vio {

class ImuFactor final : public ceres::SizedCostFunction<15, 7, 9, 7, 9> {
 public:
  /// `preintegration` is shared, not copied; its covariance must be positive definite (it is for
  /// any interval built by ImuPreintegration::Create). `gravity_w` in world (m/s^2).
  explicit ImuFactor(std::shared_ptr<const ImuPreintegration> preintegration,
                     const Eigen::Vector3d& gravity_w = GravityWorld());

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  /// S with S^T S = Sigma^-1 (lower triangular).
  const Matrix15d& sqrt_information() const { return sqrt_information_; }
  const ImuPreintegration& preintegration() const { return *preintegration_; }

 private:
  std::shared_ptr<const ImuPreintegration> preintegration_;
  Eigen::Vector3d gravity_w_;
  Matrix15d sqrt_information_;
};

}  // namespace vio
