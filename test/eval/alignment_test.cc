// Trajectory alignment: known SE(3) / Sim(3) / yaw transforms are recovered exactly, and each
// mode absorbs only its own degrees of freedom.

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "synthetic_trajectory.h"
#include "vio/core/draw_vector.h"
#include "vio/core/so3.h"
#include "vio/eval/alignment.h"
#include "vio/eval/association.h"
#include "vio/eval/trajectory_error.h"

namespace vio::eval {
namespace {

using ::testing::HasSubstr;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// The ground truth seen from another world frame e: p_e = S_g_e^-1 (p_g).
io::Trajectory ExpressInOtherWorld(const io::Trajectory& groundtruth, const Similarity& S_g_e) {
  Similarity S_e_g;
  S_e_g.scale = 1.0 / S_g_e.scale;
  S_e_g.T_g_e = Pose(S_g_e.T_g_e.q().conjugate(), -(S_g_e.T_g_e.q().conjugate() * S_g_e.T_g_e.p()) / S_g_e.scale);
  return S_e_g.Apply(groundtruth);
}

MatchedTrajectories Pairs(const io::Trajectory& groundtruth, const io::Trajectory& estimate) {
  return {groundtruth, estimate, 0};
}

double AteRmse(const MatchedTrajectories& matched, const Similarity& S) {
  return ComputeAte(matched.groundtruth, S.Apply(matched.estimate)).translation_m.rmse;
}

Similarity MakeSimilarity(const Eigen::Vector3d& rotation_vector, const Eigen::Vector3d& p, double scale) {
  Similarity S;
  S.T_g_e = Pose(so3::ExpQuaternion(rotation_vector), p);
  S.scale = scale;
  return S;
}

void ExpectSameSimilarity(const Similarity& expected, const Similarity& actual, double tolerance) {
  EXPECT_NEAR(so3::AngularDistance(expected.T_g_e.q(), actual.T_g_e.q()), 0.0, tolerance);
  EXPECT_NEAR((expected.T_g_e.p() - actual.T_g_e.p()).norm(), 0.0, tolerance);
  EXPECT_NEAR(expected.scale, actual.scale, tolerance);
}

TEST(Alignment, ParsesAndNamesModes) {
  for (const AlignmentMode mode :
       {AlignmentMode::kNone, AlignmentMode::kSe3, AlignmentMode::kSim3, AlignmentMode::kPosYaw}) {
    const StatusOr<AlignmentMode> parsed = ParseAlignmentMode(AlignmentModeName(mode));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, mode);
  }
  const StatusOr<AlignmentMode> bad = ParseAlignmentMode("SE3");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("unknown mode 'SE3'"));
}

TEST(Alignment, Se3RecoversAKnownRigidTransform) {
  const io::Trajectory gt = testing::MakeLissajousTrajectory();
  const Similarity truth = MakeSimilarity({0.3, -1.2, 2.0}, {4.0, -7.0, 1.5}, 1.0);
  const MatchedTrajectories matched = Pairs(gt, ExpressInOtherWorld(gt, truth));
  EXPECT_GT(AteRmse(matched, Similarity()), 1.0);
  const StatusOr<Similarity> S = AlignTrajectories(matched, AlignmentMode::kSe3);
  ASSERT_TRUE(S.ok()) << S.status().message();
  ExpectSameSimilarity(truth, *S, 1e-9);
  EXPECT_LT(AteRmse(matched, *S), 1e-9);
  // Orientations follow the positions' transform.
  const AbsoluteError ate = ComputeAte(matched.groundtruth, S->Apply(matched.estimate));
  EXPECT_LT(ate.rotation_deg.max, 1e-6);
}

TEST(Alignment, Sim3RecoversScaleAndSe3CannotAbsorbIt) {
  const io::Trajectory gt = testing::MakeLissajousTrajectory();
  const Similarity truth = MakeSimilarity({-0.5, 0.4, -2.5}, {-1.0, 2.0, 30.0}, 2.5);
  const MatchedTrajectories matched = Pairs(gt, ExpressInOtherWorld(gt, truth));
  const StatusOr<Similarity> sim3 = AlignTrajectories(matched, AlignmentMode::kSim3);
  ASSERT_TRUE(sim3.ok()) << sim3.status().message();
  ExpectSameSimilarity(truth, *sim3, 1e-9);
  EXPECT_LT(AteRmse(matched, *sim3), 1e-9);
  const StatusOr<Similarity> se3 = AlignTrajectories(matched, AlignmentMode::kSe3);
  ASSERT_TRUE(se3.ok());
  EXPECT_EQ(se3->scale, 1.0);
  EXPECT_GT(AteRmse(matched, *se3), 0.5);
}

TEST(Alignment, PosYawRecoversYawAndTranslation) {
  const io::Trajectory gt = testing::MakeLissajousTrajectory();
  // A yaw of -160 deg (200 deg wrapped): exercises the atan2 branch beyond +-90 deg.
  const Similarity truth = MakeSimilarity({0.0, 0.0, 200.0 * kDegToRad}, {5.0, -3.0, 0.7}, 1.0);
  const MatchedTrajectories matched = Pairs(gt, ExpressInOtherWorld(gt, truth));
  const StatusOr<Similarity> S = AlignTrajectories(matched, AlignmentMode::kPosYaw);
  ASSERT_TRUE(S.ok()) << S.status().message();
  ExpectSameSimilarity(truth, *S, 1e-9);
  EXPECT_LT(AteRmse(matched, *S), 1e-9);
}

TEST(Alignment, PosYawCannotAbsorbRollOrPitch) {
  const io::Trajectory gt = testing::MakeLissajousTrajectory();
  const Similarity tilted = MakeSimilarity(Eigen::Vector3d(3.0, -2.0, 40.0) * kDegToRad, {1.0, 1.0, 1.0}, 1.0);
  const MatchedTrajectories matched = Pairs(gt, ExpressInOtherWorld(gt, tilted));
  const StatusOr<Similarity> posyaw = AlignTrajectories(matched, AlignmentMode::kPosYaw);
  const StatusOr<Similarity> se3 = AlignTrajectories(matched, AlignmentMode::kSe3);
  ASSERT_TRUE(posyaw.ok() && se3.ok());
  // The fitted rotation is about z only, so the ~3.6 deg tilt stays in the error.
  const Eigen::Vector3d rotation_vector = so3::Log(posyaw->T_g_e.q());
  EXPECT_NEAR(rotation_vector.head<2>().norm(), 0.0, 1e-12);
  EXPECT_GT(AteRmse(matched, *posyaw), 0.03);
  EXPECT_LT(AteRmse(matched, *se3), 1e-9);
}

TEST(Alignment, NoisyPositionsGiveANearbyTransform) {
  const io::Trajectory gt = testing::MakeLissajousTrajectory();
  const Similarity truth = MakeSimilarity({0.1, 0.2, 0.3}, {1.0, 2.0, 3.0}, 1.0);
  io::Trajectory estimate = ExpressInOtherWorld(gt, truth);
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (io::StampedPose& pose : estimate) {
    pose.T_w_b = Pose(pose.T_w_b.q(), pose.T_w_b.p() + vio::DrawVector<3>(noise, rng));
  }
  const MatchedTrajectories matched = Pairs(gt, estimate);
  const StatusOr<Similarity> S = AlignTrajectories(matched, AlignmentMode::kSe3);
  ASSERT_TRUE(S.ok());
  EXPECT_LT(so3::AngularDistance(truth.T_g_e.q(), S->T_g_e.q()), 2e-3);
  EXPECT_LT((truth.T_g_e.p() - S->T_g_e.p()).norm(), 5e-3);
  // 1 cm of noise per axis: RMSE close to sqrt(3) cm.
  EXPECT_NEAR(AteRmse(matched, *S), 0.01 * std::sqrt(3.0), 2e-3);
}

TEST(Alignment, DegenerateInputIsAnErrorNotAnArbitraryRotation) {
  const io::Trajectory line = testing::MakeStraightTrajectory(50, 1.0);
  const MatchedTrajectories collinear = Pairs(line, line);
  for (const AlignmentMode mode : {AlignmentMode::kSe3, AlignmentMode::kSim3}) {
    const StatusOr<Similarity> S = AlignTrajectories(collinear, mode);
    ASSERT_FALSE(S.ok());
    EXPECT_THAT(S.status().message(), HasSubstr("collinear"));
  }
  const io::Trajectory two(line.begin(), line.begin() + 2);
  EXPECT_THAT(AlignTrajectories(Pairs(two, two), AlignmentMode::kSe3).status().message(), HasSubstr("at least 3"));
  // posyaw only needs horizontal motion, which the straight line has.
  EXPECT_TRUE(AlignTrajectories(collinear, AlignmentMode::kPosYaw).ok());

  io::Trajectory vertical = line;
  for (io::StampedPose& pose : vertical) {
    pose.T_w_b = Pose(pose.T_w_b.q(), Eigen::Vector3d(0.0, 0.0, pose.T_w_b.p().x()));
  }
  const StatusOr<Similarity> yaw = AlignTrajectories(Pairs(vertical, vertical), AlignmentMode::kPosYaw);
  ASSERT_FALSE(yaw.ok());
  EXPECT_THAT(yaw.status().message(), HasSubstr("yaw is not observable"));
  EXPECT_TRUE(AlignTrajectories(Pairs(vertical, vertical), AlignmentMode::kNone).ok());
}

}  // namespace
}  // namespace vio::eval
