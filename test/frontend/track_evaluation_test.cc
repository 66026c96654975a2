// Geometric track checks and sequence statistics, on hand-made correspondences with known answers.

#include "vio/frontend/track_evaluation.h"

#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "vio/core/parallax.h"
#include "vio/core/so3.h"

namespace vio {
namespace {

constexpr double kFx = 450.0;
constexpr double kFy = 440.0;

Eigen::Vector2d Normalized(const Eigen::Vector3d& p) { return p.hnormalized(); }

TEST(TrackEvaluation, EpipolarDistanceOfExactAndPerturbedMatches) {
  // Camera b sits 1 m along x of camera a: epipolar lines are horizontal.
  const Pose T_a_b(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1.0, 0.0, 0.0));
  const Eigen::Vector3d p_a(0.2, 0.1, 2.0);
  const Eigen::Vector2d x_a = Normalized(p_a);
  const Eigen::Vector2d x_b = Normalized(T_a_b.Inverse() * p_a);
  ASSERT_TRUE(EpipolarDistancePx(x_a, x_b, T_a_b, kFx, kFy).has_value());
  EXPECT_NEAR(*EpipolarDistancePx(x_a, x_b, T_a_b, kFx, kFy), 0.0, 1e-9);
  // Moving along the line costs nothing; across it, fy pixels per normalized unit in both images.
  EXPECT_NEAR(*EpipolarDistancePx(x_a, x_b + Eigen::Vector2d(0.05, 0.0), T_a_b, kFx, kFy), 0.0, 1e-9);
  EXPECT_NEAR(*EpipolarDistancePx(x_a, x_b + Eigen::Vector2d(0.0, 0.01), T_a_b, kFx, kFy), 0.01 * kFy, 1e-9);
  // Zero baseline: no epipolar geometry.
  EXPECT_FALSE(EpipolarDistancePx(x_a, x_b, Pose(), kFx, kFy).has_value());
}

TEST(TrackEvaluation, EpipolarDistanceIsInvariantToBaselineScaleAndHandlesRotation) {
  const Pose T_a_b(so3::ExpQuaternion(Eigen::Vector3d(0.05, -0.1, 0.02)), Eigen::Vector3d(0.3, -0.1, 0.05));
  const Eigen::Vector3d p_a(-0.4, 0.3, 3.0);
  const Eigen::Vector2d x_a = Normalized(p_a);
  const Eigen::Vector2d x_b = Normalized(T_a_b.Inverse() * p_a);
  EXPECT_NEAR(*EpipolarDistancePx(x_a, x_b, T_a_b, kFx, kFy), 0.0, 1e-9);
  const Eigen::Vector2d off = x_b + Eigen::Vector2d(0.003, -0.004);
  const Pose scaled(T_a_b.q(), 1e-4 * T_a_b.p());
  EXPECT_NEAR(*EpipolarDistancePx(x_a, off, T_a_b, kFx, kFy), *EpipolarDistancePx(x_a, off, scaled, kFx, kFy), 1e-9);
  EXPECT_GT(*EpipolarDistancePx(x_a, off, T_a_b, kFx, kFy), 0.1);
}

TEST(TrackEvaluation, RotationOnlyErrorOfPureRotation) {
  const Eigen::Quaterniond R_a_b = so3::ExpQuaternion(Eigen::Vector3d(0.0, 0.02, 0.01));
  const Eigen::Vector3d p_a(0.1, -0.2, 5.0);
  const Eigen::Vector2d x_a = Normalized(p_a);
  const Eigen::Vector2d x_b = Normalized(R_a_b.conjugate() * p_a);
  EXPECT_NEAR(*RotationOnlyErrorPx(x_a, x_b, R_a_b, kFx, kFy), 0.0, 1e-9);
  EXPECT_NEAR(*RotationOnlyErrorPx(x_a, x_b + Eigen::Vector2d(0.002, 0.0), R_a_b, kFx, kFy), 0.002 * kFx, 1e-9);
  // Behind camera b after rotation.
  const Eigen::Quaterniond flip(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()));
  EXPECT_FALSE(RotationOnlyErrorPx(x_a, x_b, flip, kFx, kFy).has_value());
}

TrackedFrame MakeFrame(double t, const std::vector<std::pair<FeatureId, Eigen::Vector2d>>& features, int length) {
  TrackedFrame frame;
  frame.t = t;
  for (const auto& [id, xy] : features) {
    FeatureObservation f;
    f.id = id;
    f.normalized = xy;
    f.track_length = length;
    frame.features.push_back(f);
  }
  return frame;
}

TEST(TrackEvaluation, SequenceStatsCountTracksOnceAndMatchById) {
  Eigen::VectorXd params(8);
  params << kFx, kFy, 320, 240, 0, 0, 0, 0;
  auto camera = CameraModel::Create(CameraModelType::kPinholeRadtan, 640, 480, params);
  ASSERT_TRUE(camera.ok());
  TrackSequenceStats stats(**camera);
  const Pose T_w_c0;
  const Pose T_w_c1(so3::ExpQuaternion(Eigen::Vector3d(0.0, 0.01, 0.0)), Eigen::Vector3d(0.1, 0.0, 0.0));
  const Eigen::Vector3d p1(0.5, 0.2, 4.0);
  const Eigen::Vector3d p2(-0.3, -0.1, 3.0);
  TrackedFrame f0 = MakeFrame(0.0, {{1, Normalized(p1)}, {2, Normalized(p2)}}, 1);
  // Frame 1: feature 2 is 0.01 (normalized) off its true position; feature 3 is new.
  const Pose T_c1_w = T_w_c1.Inverse();
  TrackedFrame f1 = MakeFrame(0.05,
                              {{1, Normalized(T_c1_w * p1)},
                               {2, Normalized(T_c1_w * p2) + Eigen::Vector2d(0, 0.01)},
                               {3, Eigen::Vector2d(0.1, 0.1)}},
                              2);
  f1.features.back().track_length = 1;
  f1.stats.tracked = 2;
  f1.stats.rejected_ransac = 2;
  stats.Add(f0, T_w_c0);
  stats.Add(f1, T_w_c1);
  const TrackSequenceSummary s = stats.Summary();
  EXPECT_EQ(s.frames, 2);
  EXPECT_DOUBLE_EQ(s.features_per_frame_mean, 2.5);
  EXPECT_DOUBLE_EQ(s.track_length_mean, 5.0 / 3.0);  // tracks 1, 2 (length 2) and 3 (length 1)
  EXPECT_DOUBLE_EQ(s.track_length_median, 2.0);
  EXPECT_DOUBLE_EQ(s.ransac_reject_ratio, 0.5);
  ASSERT_EQ(stats.geometry_errors().epipolar_px.size(), 2u);
  EXPECT_NEAR(stats.geometry_errors().epipolar_px[0], 0.0, 1e-6);
  EXPECT_GT(stats.geometry_errors().epipolar_px[1], 1.0);
  ASSERT_TRUE(s.baseline_m_median.has_value());
  EXPECT_NEAR(*s.baseline_m_median, 0.1, 1e-12);
}

TEST(Parallax, MatchesByIdAndCompensatesRotation) {
  const Eigen::Quaterniond R_older_newer = so3::ExpQuaternion(Eigen::Vector3d(0.0, 0.03, 0.0));
  const Eigen::Vector3d p(0.2, 0.1, 1.0);
  TrackedFrame older = MakeFrame(0.0, {{4, Normalized(p)}, {7, Eigen::Vector2d(0.0, 0.0)}}, 1);
  TrackedFrame newer =
      MakeFrame(0.1, {{4, Normalized(R_older_newer.conjugate() * p)}, {9, Eigen::Vector2d(0.3, 0.3)}}, 2);
  const ParallaxResult raw = ComputeParallax(older, newer);
  EXPECT_EQ(raw.num_common, 1);
  EXPECT_GT(raw.mean_normalized, 0.02);
  const ParallaxResult compensated = ComputeParallax(older, newer, R_older_newer);
  EXPECT_EQ(compensated.num_common, 1);
  EXPECT_NEAR(compensated.mean_normalized, 0.0, 1e-12);
  EXPECT_EQ(ComputeParallax(older, TrackedFrame()).num_common, 0);
}

}  // namespace
}  // namespace vio
