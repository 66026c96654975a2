#include "vio/backend/pose_manifold.h"

#include <cmath>

#include <Eigen/Geometry>

#include "vio/core/so3.h"

namespace vio {
namespace {

// Quaternion logarithm keeping the sign of q: angle 2 atan2(|xyz|, w) in [0, 2 pi), so that
// ExpQuaternion(result) == q for every unit q (so3::Log folds q into w >= 0 instead).
Eigen::Vector3d SignedQuaternionLog(const Eigen::Quaterniond& q_in) {
  const Eigen::Quaterniond q = q_in.normalized();
  const Eigen::Vector3d xyz = q.vec();
  const double sin_half = xyz.norm();
  const double w = q.w();
  constexpr double kSmallSinHalf = 1e-8;
  if (sin_half < kSmallSinHalf) {
    // Near q = 1 the series of 2 atan(s / w) / s; q = -1 is a full turn about an arbitrary axis.
    if (w > 0.0) return (2.0 / w) * (1.0 - sin_half * sin_half / (3.0 * w * w)) * xyz;
    if (sin_half == 0.0) return Eigen::Vector3d(2.0 * M_PI, 0.0, 0.0);
  }
  return (2.0 * std::atan2(sin_half, w) / sin_half) * xyz;
}

// d(q * Exp(dtheta)) / d(dtheta) at dtheta = 0 in x, y, z, w rows, divided by 1/2.
Eigen::Matrix<double, 4, 3> QuaternionRightProductMatrix(const Eigen::Quaterniond& q) {
  Eigen::Matrix<double, 4, 3> G;
  G.topRows<3>() = q.w() * Eigen::Matrix3d::Identity() + Hat(q.vec());
  G.bottomRows<1>() = -q.vec().transpose();
  return G;
}

}  // namespace

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Map<const Eigen::Vector3d> dp(delta);
  const Eigen::Map<const Eigen::Vector3d> dtheta(delta + 3);
  Eigen::Map<Eigen::Vector3d>{x_plus_delta} = PoseBlockPosition(x) + dp;
  Eigen::Map<Eigen::Quaterniond>{x_plus_delta + 3} = PoseBlockRotation(x) * so3::ExpQuaternion(dtheta);
  return true;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, kPoseBlockSize, kPoseTangentSize, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topLeftCorner<3, 3>().setIdentity();
  J.bottomRightCorner<4, 3>() = 0.5 * QuaternionRightProductMatrix(Eigen::Quaterniond(PoseBlockRotation(x)));
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<Eigen::Vector3d>{y_minus_x} = PoseBlockPosition(y) - PoseBlockPosition(x);
  Eigen::Map<Eigen::Vector3d>{y_minus_x + 3} =
      SignedQuaternionLog(PoseBlockRotation(x).conjugate() * PoseBlockRotation(y));
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<PoseAmbientJacobian>{jacobian} = AmbientJacobian(x);
  return true;
}

PoseAmbientJacobian PoseManifold::AmbientJacobian(const double* x) {
  PoseAmbientJacobian J = PoseAmbientJacobian::Zero();
  J.topLeftCorner<3, 3>().setIdentity();
  J.bottomRightCorner<3, 4>() = RotationAmbientJacobian(x);
  return J;
}

Eigen::Matrix<double, 3, 4> PoseManifold::RotationAmbientJacobian(const double* x) {
  // For a unit q, G^T G = I, so 2 G^T is the left inverse of PlusJacobian's rotation block; it
  // also annihilates the radial direction q, along which Minus (which normalizes) is constant.
  return 2.0 * QuaternionRightProductMatrix(Eigen::Quaterniond(PoseBlockRotation(x))).transpose();
}

PoseAmbientJacobian PoseManifold::MinusJacobianAt(const double* y, const double* x0) {
  // Minus(y Exp(d), x0) = Log(Exp(phi) Exp(d)) ~= phi + Jr^-1(phi) d.
  const Eigen::Vector3d phi = SignedQuaternionLog(PoseBlockRotation(x0).conjugate() * PoseBlockRotation(y));
  PoseAmbientJacobian J = AmbientJacobian(y);
  J.bottomRightCorner<3, 4>() = so3::RightJacobianInverse(phi) * J.bottomRightCorner<3, 4>();
  return J;
}

}  // namespace vio
