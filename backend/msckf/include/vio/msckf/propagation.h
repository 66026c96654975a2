#pragma once
// IMU propagation of the MSCKF's navigation state over one interval: the mean by preintegration
// (vio/core/preintegration.h, midpoint rule), the transition matrix Phi and the noise Q of the
// error state [dtheta, dp, dv, dbg, dba] (vio/msckf/state.h) from the preintegrated deltas, their
// bias Jacobians and their covariance.
//
// With the interval's deltas (dR, dv, dp) and the right perturbation of R_w_b:
//   dtheta_j = dR^T dtheta_i + dR_dbg dbg_i + n_theta
//   dv_j     = dv_i - [v_j - v_i - g dt]x R_i dtheta_i + R_i (dv_dbg dbg_i + dv_dba dba_i + n_v)
//   dp_j     = dp_i + dt dv_i - [p_j - p_i - v_i dt - g dt^2/2]x R_i dtheta_i
//              + R_i (dp_dbg dbg_i + dp_dba dba_i + n_p)
// (R_i [a]x = [R_i a]x R_i, and R_i dv = v_j - v_i - g dt). Written through the end states, Phi can
// take the first estimates of both ends (first-estimate Jacobians): with them Phi maps the
// unobservable directions of state i (yaw about g, global position) exactly onto those of state j.

#include <Eigen/Core>

#include "vio/core/imu.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/se3.h"
#include "vio/core/status.h"
#include "vio/msckf/state.h"

namespace vio::msckf {

using Matrix15d = Eigen::Matrix<double, 15, 15>;

struct PropagationResult {
  ImuState state;  ///< at the end time
  Matrix15d Phi;
  Matrix15d Q;
};

/// Propagates `state` to IMU time `t_end` with the samples of `imu` (which must cover the
/// interval). `linearization_start` is the start state Phi is evaluated at (its first estimate;
/// `state` itself without first-estimate Jacobians); the end of Phi is the propagated state.
StatusOr<PropagationResult> PropagateImu(const ImuState& state, const ImuState& linearization_start, double t_end,
                                         const ImuBuffer& imu, const ImuNoise& noise);

/// The IMU's pose at IMU time `t` (start.t < t <= end.t, `end` propagated from `start`) relative to
/// the SO(3) x R3 interpolation of the two end poses at the same fraction (vio/msckf/interpolation.h):
/// T_w_interp^-1 T_w_imu(t). Right-multiplied on the interpolated pose of two clones it removes the
/// interpolation's error on curved motion (unmodelled, it biases a non-base camera's weakly
/// observable extrinsic translation by centimetres: README, MSCKF row).
StatusOr<Pose> InterpolationCorrection(const ImuState& start, const ImuState& end, double t, const ImuBuffer& imu,
                                       const ImuNoise& noise);

}  // namespace vio::msckf
