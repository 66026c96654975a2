#include "vio/msckf/propagation.h"

#include "vio/core/preintegration.h"
#include "vio/core/so3.h"
#include "vio/msckf/interpolation.h"

namespace vio::msckf {
namespace {

// Rows / columns of the preintegration's error state [dtheta, dv, dp, dbg, dba].
constexpr int kPreTheta = 0;
constexpr int kPreV = 3;
constexpr int kPreP = 6;
constexpr int kPreBg = 9;
constexpr int kPreBa = 12;

}  // namespace

StatusOr<PropagationResult> PropagateImu(const ImuState& state, const ImuState& linearization_start, double t_end,
                                         const ImuBuffer& imu, const ImuNoise& noise) {
  StatusOr<ImuPreintegration> pre =
      ImuPreintegration::Create(imu.Slice(state.t, t_end), state.t, t_end, noise, state.bg, state.ba);
  if (!pre.ok()) return pre.status();
  const NavState start{state.q_w_b, state.p_w_b, state.v_w_b};
  const NavState end = pre->Predict(start, state.bg, state.ba, GravityWorld());

  PropagationResult out;
  out.state = state;
  out.state.t = t_end;
  out.state.q_w_b = end.q_w_b.normalized();
  out.state.p_w_b = end.p_w_b;
  out.state.v_w_b = end.v_w_b;

  const ImuState& s0 = linearization_start;
  const double dt = t_end - state.t;
  const Eigen::Vector3d g = GravityWorld();
  const Eigen::Matrix3d R_i = s0.q_w_b.toRotationMatrix();
  const Eigen::Matrix3d R_j = out.state.q_w_b.toRotationMatrix();
  const Eigen::Vector3d dv_w = out.state.v_w_b - s0.v_w_b - g * dt;
  const Eigen::Vector3d dp_w = out.state.p_w_b - s0.p_w_b - s0.v_w_b * dt - 0.5 * g * dt * dt;

  Matrix15d& Phi = out.Phi;
  Phi.setIdentity();
  Phi.block<3, 3>(kImuTheta, kImuTheta) = R_j.transpose() * R_i;
  Phi.block<3, 3>(kImuTheta, kImuBg) = pre->dR_dbg();
  Phi.block<3, 3>(kImuV, kImuTheta) = -Hat(dv_w) * R_i;
  Phi.block<3, 3>(kImuV, kImuBg) = R_i * pre->dv_dbg();
  Phi.block<3, 3>(kImuV, kImuBa) = R_i * pre->dv_dba();
  Phi.block<3, 3>(kImuP, kImuTheta) = -Hat(dp_w) * R_i;
  Phi.block<3, 3>(kImuP, kImuV) = dt * Eigen::Matrix3d::Identity();
  Phi.block<3, 3>(kImuP, kImuBg) = R_i * pre->dp_dbg();
  Phi.block<3, 3>(kImuP, kImuBa) = R_i * pre->dp_dba();

  // Noise: the preintegration's covariance, its velocity and position rows rotated into w.
  Matrix15d G = Matrix15d::Zero();
  G.block<3, 3>(kImuTheta, kPreTheta).setIdentity();
  G.block<3, 3>(kImuV, kPreV) = R_i;
  G.block<3, 3>(kImuP, kPreP) = R_i;
  G.block<3, 3>(kImuBg, kPreBg).setIdentity();
  G.block<3, 3>(kImuBa, kPreBa).setIdentity();
  out.Q = G * pre->covariance() * G.transpose();
  out.Q = 0.5 * (out.Q + out.Q.transpose()).eval();
  return out;
}

StatusOr<Pose> InterpolationCorrection(const ImuState& start, const ImuState& end, double t, const ImuBuffer& imu,
                                       const ImuNoise& noise) {
  if (!(t > start.t && t <= end.t)) {
    return Status::Error("InterpolationCorrection: time not in the interval (start, end]");
  }
  StatusOr<ImuPreintegration> pre =
      ImuPreintegration::Create(imu.Slice(start.t, t), start.t, t, noise, start.bg, start.ba);
  if (!pre.ok()) return pre.status();
  const NavState at = pre->Predict(NavState{start.q_w_b, start.p_w_b, start.v_w_b}, start.bg, start.ba, GravityWorld());
  const double lambda = (t - start.t) / (end.t - start.t);
  const Pose interpolated =
      InterpolatePose(Pose(start.q_w_b, start.p_w_b), Pose(end.q_w_b, end.p_w_b), lambda, nullptr);
  return interpolated.Inverse() * Pose(at.q_w_b.normalized(), at.p_w_b);
}

}  // namespace vio::msckf
