#include "vio/core/so3.h"

#include <cmath>

#include "lie_coefficients.h"

namespace vio {

using lie_internal::InverseJacobianCoefficient;
using lie_internal::OneMinusCosOverTheta2;
using lie_internal::SinOverTheta;
using lie_internal::ThetaMinusSinOverTheta3;

Eigen::Matrix3d Hat(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(),  //
      a.z(), 0.0, -a.x(),   //
      -a.y(), a.x(), 0.0;
  return m;
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& m) {
  return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

namespace so3 {
namespace {

// I + a Hat(phi) + b Hat(phi)^2, the shape shared by Exp and the Jacobians, written with
// Hat(phi)^2 = phi phi^T - |phi|^2 I so that no 3x3 product is needed (these sit in hot factors).
Eigen::Matrix3d IdentityPlusHatSeries(const Eigen::Vector3d& phi, double a, double b) {
  const double diagonal = 1.0 - b * phi.squaredNorm();
  const Eigen::Vector3d a_phi = a * phi;
  Eigen::Matrix3d m = (b * phi) * phi.transpose();
  m.diagonal().array() += diagonal;
  m(0, 1) -= a_phi.z();
  m(0, 2) += a_phi.y();
  m(1, 0) += a_phi.z();
  m(1, 2) -= a_phi.x();
  m(2, 0) -= a_phi.y();
  m(2, 1) += a_phi.x();
  return m;
}

}  // namespace

Eigen::Matrix3d Exp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  return IdentityPlusHatSeries(phi, SinOverTheta(theta), OneMinusCosOverTheta2(theta));
}

Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& phi) {
  const double half_theta = 0.5 * phi.norm();
  // sin(theta/2)/theta == 0.5 * sinc(theta/2): no division by a vanishing angle.
  const Eigen::Vector3d xyz = 0.5 * SinOverTheta(half_theta) * phi;
  return Eigen::Quaterniond(std::cos(half_theta), xyz.x(), xyz.y(), xyz.z());
}

Eigen::Vector3d Log(const Eigen::Matrix3d& R) {
  // Eigen's matrix-to-quaternion conversion branches on the largest diagonal element, so the
  // axis stays accurate near pi where the skew part of R vanishes.
  return Log(Eigen::Quaterniond(R));
}

Eigen::Vector3d Log(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  // q and -q are the same rotation; w >= 0 selects the angle in [0, pi].
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d xyz = q.vec();
  const double sin_half = xyz.norm();
  const double w = q.w();
  // theta = 2 atan2(|xyz|, w). Near identity theta / |xyz| = (2 / w) (1 + O(|xyz|^2)), exact in
  // doubles below this bound, which also avoids dividing zero by zero.
  constexpr double kSmallSinHalf = 1e-8;
  if (sin_half < kSmallSinHalf) return (2.0 / w) * xyz;
  return (2.0 * std::atan2(sin_half, w) / sin_half) * xyz;
}

Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  return IdentityPlusHatSeries(phi, -OneMinusCosOverTheta2(theta), ThetaMinusSinOverTheta3(theta));
}

Eigen::Matrix3d RightJacobianInverse(const Eigen::Vector3d& phi) {
  return IdentityPlusHatSeries(phi, 0.5, InverseJacobianCoefficient(phi.norm()));
}

Eigen::Matrix3d LeftJacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  return IdentityPlusHatSeries(phi, OneMinusCosOverTheta2(theta), ThetaMinusSinOverTheta3(theta));
}

Eigen::Matrix3d LeftJacobianInverse(const Eigen::Vector3d& phi) {
  return IdentityPlusHatSeries(phi, -0.5, InverseJacobianCoefficient(phi.norm()));
}

double AngularDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = (a.conjugate() * b).normalized();
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

}  // namespace so3
}  // namespace vio
