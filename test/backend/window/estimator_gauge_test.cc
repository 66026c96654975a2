// The manifold that fixes the sliding window's gauge (position and yaw of the oldest state).

#include <random>

#include <gtest/gtest.h>

#include "../../../backend/window/src/estimator_types.h"
#include "manifold_test_util.h"
#include "vio/core/so3.h"

namespace vio::estimator_internal {
namespace {

using ceres::Vector;
using test::RandomPoseBlock;

constexpr double kTolerance = 1e-9;

Vector RandomTilt(std::mt19937& rng, double scale) {
  std::normal_distribution<double> normal(0.0, scale);
  Vector delta(GaugeFixedPoseManifold::kTangentSize);
  delta << normal(rng), normal(rng);
  return delta;
}

Vector PlusOf(const GaugeFixedPoseManifold& manifold, const Vector& x, const Vector& delta) {
  Vector y(kPoseBlockSize);
  EXPECT_TRUE(manifold.Plus(x.data(), delta.data(), y.data()));
  return y;
}

TEST(GaugeFixedPoseManifold, InvariantsAndJacobiansHoldAtRandomPoints) {
  const GaugeFixedPoseManifold manifold;
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Vector x = RandomPoseBlock(rng);
    const Vector delta = RandomTilt(rng, 0.5);
    // Plus(Minus(y, x), x) == y holds on the manifold's orbit of x: the poses that differ from x
    // by a tilt only.
    const Vector y = PlusOf(manifold, x, RandomTilt(rng, 0.5));
    EXPECT_THAT(manifold, XPlusZeroIsXAt(x, kTolerance));
    EXPECT_THAT(manifold, XMinusXIsZeroAt(x, kTolerance));
    EXPECT_THAT(manifold, MinusPlusIsIdentityAt(x, delta, kTolerance));
    EXPECT_THAT(manifold, PlusMinusIsIdentityAt(x, y, kTolerance));
    EXPECT_THAT(manifold, HasCorrectPlusJacobianAt(x, kTolerance));
    EXPECT_THAT(manifold, HasCorrectMinusJacobianAt(x, kTolerance));
    EXPECT_THAT(manifold, MinusPlusJacobianIsIdentityAt(x, kTolerance));
    EXPECT_THAT(manifold, HasCorrectRightMultiplyByPlusJacobianAt(x, kTolerance));
  }
}

TEST(GaugeFixedPoseManifold, StepsKeepPositionAndYawAboutGravity) {
  const GaugeFixedPoseManifold manifold;
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector x = RandomPoseBlock(rng);
    const Vector delta = RandomTilt(rng, 0.3);
    const Vector y = PlusOf(manifold, x, delta);
    EXPECT_LT((y.head<3>() - x.head<3>()).norm(), kTolerance);
    // The world-frame rotation from x to y has no component about the world z axis.
    const Eigen::Quaterniond q_x(Eigen::Vector4d(x.tail<4>()));
    const Eigen::Quaterniond q_y(Eigen::Vector4d(y.tail<4>()));
    const Eigen::Vector3d w = so3::Log(q_y * q_x.conjugate());
    EXPECT_NEAR(w.z(), 0.0, kTolerance);
    EXPECT_NEAR(w.x(), delta[0], kTolerance);
    EXPECT_NEAR(w.y(), delta[1], kTolerance);
  }
}

}  // namespace
}  // namespace vio::estimator_internal
