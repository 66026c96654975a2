#include "vio/backend/pose_manifold.h"

#include <random>

#include <gtest/gtest.h>

#include "manifold_test_util.h"
#include "vio/core/so3.h"

namespace vio {
namespace {

using ceres::Vector;
using test::RandomPoseBlock;

Vector RandomTangent(std::mt19937& rng, double rotation_scale) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Vector delta(6);
  for (int i = 0; i < 3; ++i) delta[i] = normal(rng);
  for (int i = 3; i < 6; ++i) delta[i] = rotation_scale * normal(rng);
  return delta;
}

TEST(PoseManifold, InvariantsHoldAtRandomPoints) {
  const PoseManifold manifold;
  std::mt19937 rng(7);
  constexpr double kTolerance = 1e-9;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector x = RandomPoseBlock(rng);
    // Rotation steps below pi, where Minus(Plus(x, delta), x) == delta must hold; y anywhere on
    // the manifold, including the q.w < 0 hemisphere relative to x.
    const Vector delta = RandomTangent(rng, 0.8);
    const Vector y = RandomPoseBlock(rng);
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kTolerance);
  }
}

TEST(PoseManifold, PlusIsRightMultiplicativeOnRotationAndAdditiveOnPosition) {
  const PoseManifold manifold;
  const Eigen::Quaterniond q = so3::ExpQuaternion(Eigen::Vector3d(0.3, -0.2, 1.1));
  const Eigen::Vector3d p(1.0, 2.0, 3.0);
  const Eigen::Vector3d dp(0.1, -0.2, 0.3);
  const Eigen::Vector3d dtheta(0.05, 0.4, -0.1);
  const PoseBlock x = ToPoseBlock(Pose(q, p));
  Eigen::Matrix<double, 6, 1> delta;
  delta << dp, dtheta;
  PoseBlock result;
  ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), result.data()));
  const Eigen::Quaterniond expected_q = q * so3::ExpQuaternion(dtheta);
  EXPECT_LT((result.head<3>() - (p + dp)).norm(), 1e-15);
  EXPECT_LT(so3::AngularDistance(Eigen::Quaterniond(PoseBlockRotation(result.data())), expected_q), 1e-12);
  // Not the left-multiplicative convention.
  const Eigen::Quaterniond left_q = so3::ExpQuaternion(dtheta) * q;
  EXPECT_GT(so3::AngularDistance(Eigen::Quaterniond(PoseBlockRotation(result.data())), left_q), 1e-3);
}

TEST(PoseManifold, AmbientJacobianTimesPlusJacobianIsIdentity) {
  std::mt19937 rng(11);
  const PoseManifold manifold;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector x = RandomPoseBlock(rng);
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
    manifold.PlusJacobian(x.data(), plus.data());
    const Eigen::Matrix<double, 6, 6> product = PoseManifold::AmbientJacobian(x.data()) * plus;
    EXPECT_LT((product - Eigen::Matrix<double, 6, 6>::Identity()).norm(), 1e-12);
  }
}

// MinusJacobianAt(y, x0) against central differences of Minus(Plus(y, d), x0) in d.
TEST(PoseManifold, MinusJacobianAtMatchesNumericAwayFromLinearizationPoint) {
  std::mt19937 rng(13);
  const PoseManifold manifold;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector x0 = RandomPoseBlock(rng);
    Vector y(7);
    manifold.Plus(x0.data(), RandomTangent(rng, 0.7).data(), y.data());
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
    manifold.PlusJacobian(y.data(), plus.data());
    const Eigen::Matrix<double, 6, 6> analytic = PoseManifold::MinusJacobianAt(y.data(), x0.data()) * plus;
    Eigen::Matrix<double, 6, 6> numeric;
    constexpr double kStep = 1e-6;
    for (int k = 0; k < 6; ++k) {
      Vector d = Vector::Zero(6);
      Vector y_plus(7), y_minus(7), m_plus(6), m_minus(6);
      d[k] = kStep;
      manifold.Plus(y.data(), d.data(), y_plus.data());
      d[k] = -kStep;
      manifold.Plus(y.data(), d.data(), y_minus.data());
      manifold.Minus(y_plus.data(), x0.data(), m_plus.data());
      manifold.Minus(y_minus.data(), x0.data(), m_minus.data());
      numeric.col(k) = (m_plus - m_minus) / (2.0 * kStep);
    }
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-7) << "analytic\n" << analytic << "\nnumeric\n" << numeric;
  }
}

}  // namespace
}  // namespace vio
