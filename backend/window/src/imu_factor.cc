#include "vio/backend/imu_factor.h"

#include <utility>

#include <glog/logging.h>
#include <Eigen/Cholesky>

#include "vio/backend/parameter_blocks.h"
#include "vio/backend/pose_manifold.h"
#include "vio/core/so3.h"

namespace vio {
namespace {

using Matrix15x6 = Eigen::Matrix<double, 15, 6>;
using Matrix15x9 = Eigen::Matrix<double, 15, 9>;

// Residual rows and speed-bias columns.
constexpr int kRotation = 0;
constexpr int kVelocity = 3;
constexpr int kPosition = 6;
constexpr int kGyroBias = 9;
constexpr int kAccelBias = 12;
// Tangent columns of a pose block and of a speed-bias block.
constexpr int kTangentPosition = 0;
constexpr int kTangentRotation = 3;
constexpr int kSpeed = 0;
constexpr int kBiasGyro = 3;
constexpr int kBiasAccel = 6;

// S = L^-1 for Sigma = L L^T: then S^T S = Sigma^-1 without forming the inverse explicitly.
Matrix15d SqrtInformation(const Matrix15d& covariance) {
  const Eigen::LLT<Matrix15d> llt(covariance);
  CHECK(llt.info() == Eigen::Success) << "IMU preintegration covariance is not positive definite";
  Matrix15d S = Matrix15d::Identity();
  llt.matrixL().solveInPlace(S);
  return S;
}

}  // namespace

ImuFactor::ImuFactor(std::shared_ptr<const ImuPreintegration> preintegration, const Eigen::Vector3d& gravity_w)
    : preintegration_(std::move(preintegration)), gravity_w_(gravity_w) {
  CHECK(preintegration_ != nullptr);
  sqrt_information_ = SqrtInformation(preintegration_->covariance());
}

bool ImuFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const ImuPreintegration& pre = *preintegration_;
  const Eigen::Vector3d p_i = PoseBlockPosition(parameters[0]);
  const Eigen::Quaterniond q_i(PoseBlockRotation(parameters[0]));
  const Eigen::Map<const SpeedBiasBlock> sb_i(parameters[1]);
  const Eigen::Vector3d p_j = PoseBlockPosition(parameters[2]);
  const Eigen::Quaterniond q_j(PoseBlockRotation(parameters[2]));
  const Eigen::Map<const SpeedBiasBlock> sb_j(parameters[3]);
  const Eigen::Vector3d v_i = sb_i.segment<3>(kSpeed), bg_i = sb_i.segment<3>(kBiasGyro);
  const Eigen::Vector3d ba_i = sb_i.segment<3>(kBiasAccel);
  const Eigen::Vector3d v_j = sb_j.segment<3>(kSpeed), bg_j = sb_j.segment<3>(kBiasGyro);
  const Eigen::Vector3d ba_j = sb_j.segment<3>(kBiasAccel);
  const double dt = pre.dt();

  const Eigen::Quaterniond dq = pre.CorrectedDeltaQ(bg_i);
  const Eigen::Matrix3d Rt_i = q_i.toRotationMatrix().transpose();
  const Eigen::Vector3d velocity_change = v_j - v_i - gravity_w_ * dt;
  const Eigen::Vector3d position_change = p_j - p_i - v_i * dt - 0.5 * gravity_w_ * dt * dt;

  Eigen::Matrix<double, 15, 1> r;
  const Eigen::Vector3d r_theta = so3::Log(dq.conjugate() * q_i.conjugate() * q_j);
  r.segment<3>(kRotation) = r_theta;
  r.segment<3>(kVelocity) = Rt_i * velocity_change - pre.CorrectedDeltaV(bg_i, ba_i);
  r.segment<3>(kPosition) = Rt_i * position_change - pre.CorrectedDeltaP(bg_i, ba_i);
  r.segment<3>(kGyroBias) = bg_j - bg_i;
  r.segment<3>(kAccelBias) = ba_j - ba_i;
  Eigen::Map<Eigen::Matrix<double, 15, 1>>{residuals} = sqrt_information_ * r;
  if (jacobians == nullptr) return true;

  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Jr_inv = so3::RightJacobianInverse(r_theta);
  if (jacobians[0] != nullptr) {
    Matrix15x6 J = Matrix15x6::Zero();
    J.block<3, 3>(kRotation, kTangentRotation) = -Jr_inv * (q_j.conjugate() * q_i).toRotationMatrix();
    J.block<3, 3>(kVelocity, kTangentRotation) = Hat(Rt_i * velocity_change);
    J.block<3, 3>(kPosition, kTangentPosition) = -Rt_i;
    J.block<3, 3>(kPosition, kTangentRotation) = Hat(Rt_i * position_change);
    Eigen::Map<Eigen::Matrix<double, 15, 7, Eigen::RowMajor>>{jacobians[0]} =
        sqrt_information_ * J * PoseManifold::AmbientJacobian(parameters[0]);
  }
  if (jacobians[1] != nullptr) {
    const Eigen::Vector3d bias_rotation = pre.dR_dbg() * (bg_i - pre.linearization_bg());
    Matrix15x9 J = Matrix15x9::Zero();
    J.block<3, 3>(kRotation, kBiasGyro) =
        -Jr_inv * so3::Exp(r_theta).transpose() * so3::RightJacobian(bias_rotation) * pre.dR_dbg();
    J.block<3, 3>(kVelocity, kSpeed) = -Rt_i;
    J.block<3, 3>(kVelocity, kBiasGyro) = -pre.dv_dbg();
    J.block<3, 3>(kVelocity, kBiasAccel) = -pre.dv_dba();
    J.block<3, 3>(kPosition, kSpeed) = -Rt_i * dt;
    J.block<3, 3>(kPosition, kBiasGyro) = -pre.dp_dbg();
    J.block<3, 3>(kPosition, kBiasAccel) = -pre.dp_dba();
    J.block<3, 3>(kGyroBias, kBiasGyro) = -I;
    J.block<3, 3>(kAccelBias, kBiasAccel) = -I;
    Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>>{jacobians[1]} = sqrt_information_ * J;
  }
  if (jacobians[2] != nullptr) {
    Matrix15x6 J = Matrix15x6::Zero();
    J.block<3, 3>(kRotation, kTangentRotation) = Jr_inv;
    J.block<3, 3>(kPosition, kTangentPosition) = Rt_i;
    Eigen::Map<Eigen::Matrix<double, 15, 7, Eigen::RowMajor>>{jacobians[2]} =
        sqrt_information_ * J * PoseManifold::AmbientJacobian(parameters[2]);
  }
  if (jacobians[3] != nullptr) {
    Matrix15x9 J = Matrix15x9::Zero();
    J.block<3, 3>(kVelocity, kSpeed) = Rt_i;
    J.block<3, 3>(kGyroBias, kBiasGyro) = I;
    J.block<3, 3>(kAccelBias, kBiasAccel) = I;
    Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>>{jacobians[3]} = sqrt_information_ * J;
  }
  return true;
}

}  // namespace vio
