#pragma once
// The reprojection residual of the initializer's bundle adjustments: the vision-only one of the SfM
// (sfm.cc) and the joint visual-gyroscope one of stage 1 (gyro_alignment.cc).
//
// Parameter blocks and residual order:
//   q_c_c0   [4]  Eigen storage x, y, z, w (R_c_c0).
//   t        [3]  with p_c = R_c_c0 p_c0 + t.
//   p_c0     [3]  the point in the first camera.
//   residual [2]  (projection - observation) on the normalized image plane, divided by sigma.
// The Jacobian in q_c_c0 is that of Eigen's rotation of a vector by q = [v, w],
// p + 2 w (v x p) + 2 v x (v x p), in the four coefficients: any manifold of unit quaternions (the
// SfM's EigenQuaternionManifold, stage 1's RightQuaternionManifold) composes with it.

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

namespace vio {

class SfmReprojectionFactor : public ceres::SizedCostFunction<2, 4, 3, 3> {
 public:
  /// `xy`: the observation on the normalized image plane; `sigma`: its standard deviation there.
  SfmReprojectionFactor(const Eigen::Vector2d& xy, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector2d xy_;
  double inv_sigma_;
};

}  // namespace vio
