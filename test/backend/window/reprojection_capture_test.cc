// The shared capture poses of the imu-interpolation reprojection factor (an estimator-internal
// cache): a factor reading a matching cache computes exactly what it computes alone, and a cache
// filled at other inputs is ignored.

#include <array>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "../../../backend/window/src/reprojection_transfer.h"
#include "factor_test_util.h"
#include "jacobian_check.h"
#include "vio/backend/parameter_blocks.h"
#include "vio/backend/pose_manifold.h"
#include "vio/backend/reprojection_factor_imu_interp.h"
#include "vio/core/so3.h"

namespace vio {
namespace {

using backend_internal::CapturePoseCache;
using backend_internal::MotionOf;
using test::JacobiansMatchNumeric;
using test::RandomVector;

constexpr double kSqrtInformation = 460.0;

// A reprojection scene with the two observations' constant motion.
struct Scene : test::ReprojectionScene {
  InterpolatedObservation host_obs, target_obs;
};

Scene RandomScene(std::mt19937& rng) {
  Scene s;
  static_cast<test::ReprojectionScene&>(s) = test::RandomReprojectionScene(rng);
  s.host_obs = test::RandomInterpolatedObservation(rng, s.uv_host);
  s.target_obs = test::RandomInterpolatedObservation(rng, Eigen::Vector2d(RandomVector(rng, 0.3).head<2>()));
  return s;
}

struct Evaluation {
  bool ok = false;
  Eigen::Vector2d residual;
  std::array<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>, 3> poses;
  std::array<Eigen::Vector2d, 2> scalars;
};

Evaluation Evaluate(const ceres::CostFunction& factor, Scene& s) {
  Evaluation e;
  double* jacobians[] = {e.poses[0].data(), e.poses[1].data(), e.poses[2].data(), e.scalars[0].data(),
                         e.scalars[1].data()};
  e.ok = factor.Evaluate(s.Parameters().data(), e.residual.data(), jacobians);
  return e;
}

void ExpectIdentical(const Evaluation& a, const Evaluation& b) {
  ASSERT_TRUE(a.ok);
  ASSERT_TRUE(b.ok);
  EXPECT_EQ(a.residual, b.residual);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(a.poses[k], b.poses[k]) << "pose block " << k;
  for (int k = 0; k < 2; ++k) EXPECT_EQ(a.scalars[k], b.scalars[k]) << "scalar block " << k;
}

// The factor reading these caches evaluates exactly as the factor without them.
void ExpectSameAsUncached(Scene& s, const CapturePoseCache& host_cache, const CapturePoseCache& target_cache) {
  const ReprojectionFactorImuInterp alone(s.host_obs, s.target_obs, kSqrtInformation);
  const ReprojectionFactorImuInterp cached(s.host_obs, s.target_obs, kSqrtInformation, &host_cache, &target_cache);
  ExpectIdentical(Evaluate(alone, s), Evaluate(cached, s));
}

TEST(ReprojectionCaptureTest, MatchingCacheGivesExactlyTheUncachedFactor) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    Scene s = RandomScene(rng);
    CapturePoseCache host_cache, target_cache;
    host_cache.Update(s.host.data(), MotionOf(s.host_obs, s.td));
    target_cache.Update(s.target.data(), MotionOf(s.target_obs, s.td));
    ASSERT_NE(host_cache.Find(s.host.data(), MotionOf(s.host_obs, s.td)), nullptr);

    ExpectSameAsUncached(s, host_cache, target_cache);
  }
}

TEST(ReprojectionCaptureTest, CacheFilledAtOtherInputsIsIgnored) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    Scene s = RandomScene(rng);
    const Scene other = RandomScene(rng);
    CapturePoseCache host_cache, target_cache;
    // Host cache at another pose, target cache at another td.
    host_cache.Update(other.host.data(), MotionOf(s.host_obs, s.td));
    target_cache.Update(s.target.data(), MotionOf(s.target_obs, s.td + 1e-3));
    EXPECT_EQ(host_cache.Find(s.host.data(), MotionOf(s.host_obs, s.td)), nullptr);
    EXPECT_EQ(target_cache.Find(s.target.data(), MotionOf(s.target_obs, s.td)), nullptr);

    ExpectSameAsUncached(s, host_cache, target_cache);
  }
}

TEST(ReprojectionCaptureTest, CachedFactorJacobiansMatchNumeric) {
  std::mt19937 rng(13);
  const PoseManifold pose_manifold;
  for (int trial = 0; trial < 10; ++trial) {
    Scene s = RandomScene(rng);
    CapturePoseCache host_cache, target_cache;
    host_cache.Update(s.host.data(), MotionOf(s.host_obs, s.td));
    target_cache.Update(s.target.data(), MotionOf(s.target_obs, s.td));
    const ReprojectionFactorImuInterp cached(s.host_obs, s.target_obs, kSqrtInformation, &host_cache, &target_cache);
    EXPECT_TRUE(JacobiansMatchNumeric(cached, s.Parameters(),
                                      {&pose_manifold, &pose_manifold, &pose_manifold, nullptr, nullptr}))
        << "trial " << trial;
  }
}

}  // namespace
}  // namespace vio
