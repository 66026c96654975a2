// The gauge of the sliding window: see GaugeFixedPoseManifold in estimator_types.h.

#include <Eigen/Geometry>

#include "estimator_types.h"
#include "vio/core/so3.h"

namespace vio::estimator_internal {
namespace {

using Matrix7x2 = Eigen::Matrix<double, kPoseBlockSize, GaugeFixedPoseManifold::kTangentSize, Eigen::RowMajor>;
using Matrix2x7 = Eigen::Matrix<double, GaugeFixedPoseManifold::kTangentSize, kPoseBlockSize, Eigen::RowMajor>;

}  // namespace

bool GaugeFixedPoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Quaterniond q(PoseBlockRotation(x));
  const Eigen::Quaterniond tilted = (so3::ExpQuaternion(Eigen::Vector3d(delta[0], delta[1], 0.0)) * q).normalized();
  Eigen::Map<Eigen::Vector3d>{x_plus_delta} = PoseBlockPosition(x);
  Eigen::Map<Eigen::Vector4d>{x_plus_delta + 3} = tilted.coeffs();
  return true;
}

bool GaugeFixedPoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  // d/dw of (1, w / 2) * q at w = 0: vector part 0.5 (q_w I - [q_v]x), scalar part -0.5 q_v^T.
  const Eigen::Quaterniond q(PoseBlockRotation(x));
  Eigen::Matrix<double, 4, 3> d;
  d.topRows<3>() = 0.5 * (q.w() * Eigen::Matrix3d::Identity() - Hat(q.vec()));
  d.bottomRows<1>() = -0.5 * q.vec().transpose();
  Eigen::Map<Matrix7x2> J(jacobian);
  J.setZero();
  J.bottomRows<4>() = d.leftCols<kTangentSize>();
  return true;
}

bool GaugeFixedPoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Quaterniond q_x(PoseBlockRotation(x));
  const Eigen::Quaterniond q_y(PoseBlockRotation(y));
  const Eigen::Vector3d w = so3::Log(q_y * q_x.conjugate());
  y_minus_x[0] = w.x();
  y_minus_x[1] = w.y();
  return true;
}

bool GaugeFixedPoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  // Log(q_y * q_x^-1) ~= 2 vec(q_y * q_x^-1) near y = x: d/d q_y of that vector part is
  // 2 [q_x.w I + [q_x.v]x | -q_x.v].
  const Eigen::Quaterniond q(PoseBlockRotation(x));
  Eigen::Matrix<double, 3, 4> d;
  d.leftCols<3>() = 2.0 * (q.w() * Eigen::Matrix3d::Identity() + Hat(q.vec()));
  d.rightCols<1>() = -2.0 * q.vec();
  Eigen::Map<Matrix2x7> J(jacobian);
  J.setZero();
  J.rightCols<4>() = d.topRows<kTangentSize>();
  return true;
}

}  // namespace vio::estimator_internal
