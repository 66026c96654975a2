#pragma once
// SO(3) with the exponential-map parametrization. Rotation vectors `phi` are in radians.
// R = Exp(phi); Log is defined for all rotations, angle in [0, pi].
// Jacobians follow Forster et al. / Barfoot: Exp(phi + dphi) ~= Exp(phi) Exp(Jr(phi) dphi)
//                                            Exp(phi + dphi) ~= Exp(Jl(phi) dphi) Exp(phi).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vio {

/// Skew-symmetric matrix: Hat(a) * b == a.cross(b).
Eigen::Matrix3d Hat(const Eigen::Vector3d& a);
/// Inverse of Hat; takes the skew part of a general matrix.
Eigen::Vector3d Vee(const Eigen::Matrix3d& m);

namespace so3 {

Eigen::Matrix3d Exp(const Eigen::Vector3d& phi);
Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& phi);
Eigen::Vector3d Log(const Eigen::Matrix3d& R);
Eigen::Vector3d Log(const Eigen::Quaterniond& q);

Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& phi);
Eigen::Matrix3d RightJacobianInverse(const Eigen::Vector3d& phi);
Eigen::Matrix3d LeftJacobian(const Eigen::Vector3d& phi);
Eigen::Matrix3d LeftJacobianInverse(const Eigen::Vector3d& phi);

/// Rotation angle between two rotations in radians, in [0, pi].
double AngularDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace so3
}  // namespace vio
