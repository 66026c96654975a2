#pragma once
// Rigid transforms. A `Pose` named T_a_b maps points from frame b into frame a:
//   p_a = T_a_b * p_b,  T_a_c = T_a_b * T_b_c.
// Tangent vectors are ordered [rho (translation part); phi (rotation part)], 6x1,
// with T = Exp(xi) as in Barfoot's "State Estimation for Robotics".

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vio {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

class Pose {
 public:
  Pose() : q_(Eigen::Quaterniond::Identity()), p_(Eigen::Vector3d::Zero()) {}
  /// `q` is normalized here.
  Pose(const Eigen::Quaterniond& q, const Eigen::Vector3d& p) : q_(q.normalized()), p_(p) {}
  Pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) : q_(Eigen::Quaterniond(R).normalized()), p_(p) {}
  static Pose FromMatrix(const Eigen::Matrix4d& T);

  const Eigen::Quaterniond& q() const { return q_; }
  Eigen::Matrix3d R() const { return q_.toRotationMatrix(); }
  const Eigen::Vector3d& p() const { return p_; }
  Eigen::Matrix4d Matrix() const;

  Pose Inverse() const { return Pose(q_.conjugate(), -(q_.conjugate() * p_)); }
  Pose operator*(const Pose& other) const { return Pose(q_ * other.q_, q_ * other.p_ + p_); }
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return q_ * point + p_; }

  /// Adjoint: Exp(Ad(T) xi) = T Exp(xi) T^-1.
  Matrix6d Adjoint() const;

 private:
  Eigen::Quaterniond q_;
  Eigen::Vector3d p_;
};

namespace se3 {

Pose Exp(const Vector6d& xi);
Vector6d Log(const Pose& T);
/// 4x4 matrix of the Lie algebra element.
Eigen::Matrix4d Hat(const Vector6d& xi);
Vector6d Vee(const Eigen::Matrix4d& m);

Matrix6d RightJacobian(const Vector6d& xi);
Matrix6d RightJacobianInverse(const Vector6d& xi);
Matrix6d LeftJacobian(const Vector6d& xi);
Matrix6d LeftJacobianInverse(const Vector6d& xi);

/// Interpolates on SO(3) x R3 (rotation by slerp on the geodesic, translation linearly),
/// as mc-VINS (Eckenhoff et al. eq. 20-28) does; `alpha` in [0, 1] from a to b.
Pose InterpolateSo3xR3(const Pose& a, const Pose& b, double alpha);

}  // namespace se3
}  // namespace vio
