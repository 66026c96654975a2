// InterpolatePose: SO(3) x R3 interpolation of sampled poses at arbitrary times.

#include "vio/core/pose_interpolation.h"

#include <vector>

#include <gtest/gtest.h>

#include "vio/core/so3.h"

namespace vio {
namespace {

std::vector<double> Times() { return {1.0, 2.0, 4.0}; }

std::vector<Pose> Poses() {
  return {Pose(), Pose(so3::ExpQuaternion(Eigen::Vector3d(0.0, 0.0, 0.4)), Eigen::Vector3d(2.0, 0.0, 0.0)),
          Pose(so3::ExpQuaternion(Eigen::Vector3d(0.0, 0.0, 0.4)), Eigen::Vector3d(2.0, 4.0, 0.0))};
}

TEST(PoseInterpolation, InterpolatesWithinTheBracketingSamples) {
  const auto mid = InterpolatePose(Times(), Poses(), 1.5);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->p().x(), 1.0, 1e-12);
  EXPECT_NEAR(so3::Log(mid->q()).z(), 0.2, 1e-12);
  // Second interval, unequal spacing: a quarter of the way from 2 s to 4 s.
  const auto later = InterpolatePose(Times(), Poses(), 2.5);
  ASSERT_TRUE(later.has_value());
  EXPECT_NEAR((later->p() - Eigen::Vector3d(2.0, 1.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(so3::Log(later->q()).z(), 0.4, 1e-12);
}

TEST(PoseInterpolation, SamplesAreReturnedExactly) {
  const std::vector<Pose> poses = Poses();
  const std::vector<double> times = Times();
  for (size_t k = 0; k < times.size(); ++k) {
    const auto pose = InterpolatePose(times, poses, times[k]);
    ASSERT_TRUE(pose.has_value()) << k;
    EXPECT_NEAR((pose->p() - poses[k].p()).norm(), 0.0, 1e-12) << k;
    EXPECT_NEAR(so3::AngularDistance(pose->q(), poses[k].q()), 0.0, 1e-12) << k;
  }
}

TEST(PoseInterpolation, OutsideTheSamplesOrMismatchedInputIsNullopt) {
  EXPECT_FALSE(InterpolatePose(Times(), Poses(), 0.99).has_value());
  EXPECT_FALSE(InterpolatePose(Times(), Poses(), 4.01).has_value());
  EXPECT_FALSE(InterpolatePose({}, {}, 1.0).has_value());
  EXPECT_FALSE(InterpolatePose({1.0, 2.0}, Poses(), 1.5).has_value());
}

}  // namespace
}  // namespace vio
