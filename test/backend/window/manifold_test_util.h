#pragma once
// Shared by the tests of the pose-block manifolds: random pose blocks and the names Ceres'
// manifold matchers need.

#include <random>

#include <ceres/manifold_test_utils.h>
#include <Eigen/Core>

#include "vio/backend/parameter_blocks.h"
#include "vio/core/draw_vector.h"

namespace vio::test {

/// A pose block [p (3), q xyzw (4)] with a uniformly random rotation and a position of ~3 m.
inline ceres::Vector RandomPoseBlock(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector4d q = vio::DrawVector<4>(normal, rng);
  ceres::Vector x(kPoseBlockSize);
  x << 3.0 * normal(rng), 3.0 * normal(rng), 3.0 * normal(rng), q.normalized();
  return x;
}

}  // namespace vio::test

// EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD and the EXPECT_THAT calls name these matchers unqualified.
namespace vio {
using ceres::HasCorrectMinusJacobianAt;
using ceres::HasCorrectPlusJacobianAt;
using ceres::HasCorrectRightMultiplyByPlusJacobianAt;
using ceres::MinusPlusIsIdentityAt;
using ceres::MinusPlusJacobianIsIdentityAt;
using ceres::PlusMinusIsIdentityAt;
using ceres::XMinusXIsZeroAt;
using ceres::XPlusZeroIsXAt;
}  // namespace vio
