// ATE statistics and RPE over travelled distance (rpg_trajectory_evaluation's definition).

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "synthetic_trajectory.h"
#include "vio/eval/trajectory_error.h"

namespace vio::eval {
namespace {

using ::testing::HasSubstr;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

TEST(ComputeStatistics, MatchesHandComputedValues) {
  const ErrorStatistics s = ComputeStatistics({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 4.0);
  EXPECT_EQ(ComputeStatistics({5.0, 1.0, 3.0}).median, 3.0);
  const ErrorStatistics empty = ComputeStatistics({});
  EXPECT_EQ(empty.count, 0);
  EXPECT_TRUE(std::isnan(empty.rmse) && std::isnan(empty.median));
}

TEST(ComputeAte, MeasuresPositionAndRotationDifferences) {
  io::Trajectory gt = testing::MakeStraightTrajectory(3, 1.0);
  io::Trajectory est = gt;
  est[1].T_w_b = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())),
                      est[1].T_w_b.p() + Eigen::Vector3d(0.0, 0.3, 0.4));
  const AbsoluteError ate = ComputeAte(gt, est);
  EXPECT_DOUBLE_EQ(ate.translation_m.max, 0.5);
  EXPECT_DOUBLE_EQ(ate.translation_m.min, 0.0);
  EXPECT_NEAR(ate.translation_m.rmse, std::sqrt(0.25 / 3.0), 1e-15);
  EXPECT_NEAR(ate.rotation_deg.max, 0.1 * kRadToDeg, 1e-12);
}

TEST(PathLength, SumsSegmentLengths) {
  EXPECT_NEAR(PathLength(testing::MakeStraightTrajectory(101, 2.0)), 20.0, 1e-12);
  EXPECT_EQ(PathLength({}), 0.0);
}

// 100 m straight at 1 m/s sampled every 10 cm; the estimate's positions grow 2 % too fast.
TEST(ComputeRpe, ConstantScaleDriftGivesConstantPercentError) {
  const io::Trajectory gt = testing::MakeStraightTrajectory(1001, 1.0);
  io::Trajectory est = gt;
  constexpr double kDrift = 0.02;
  for (io::StampedPose& pose : est) pose.T_w_b = Pose(pose.T_w_b.q(), (1.0 + kDrift) * pose.T_w_b.p());
  RpeOptions options;
  options.lengths_m = {10.0, 40.0};
  // Less than half the 10 cm spacing: only exact-length pairs count.
  options.max_length_mismatch = 0.002;
  const StatusOr<std::vector<RelativeError>> rpe = ComputeRpe(gt, est, options);
  ASSERT_TRUE(rpe.ok()) << rpe.status().message();
  ASSERT_EQ(rpe->size(), 2u);
  for (const RelativeError& e : *rpe) {
    const int expected_pairs = static_cast<int>(std::lround((100.0 - e.length_m) / 0.1)) + 1;
    EXPECT_EQ(e.translation_m.count, expected_pairs) << e.length_m;
    EXPECT_NEAR(e.translation_m.mean, kDrift * e.length_m, 1e-9);
    EXPECT_NEAR(e.translation_m.max - e.translation_m.min, 0.0, 1e-9);
    EXPECT_NEAR(e.translation_percent.median, kDrift * 100.0, 1e-8);
    EXPECT_NEAR(e.rotation_deg.max, 0.0, 1e-9);
  }
}

TEST(ComputeRpe, EndPairsWithinTheLengthToleranceAreUsed) {
  // rpg accepts an end pose whose travelled distance is within 20 % of the length: from
  // start distances up to 92 m, the 100 m end is within 2 m of the 10 m target.
  const io::Trajectory gt = testing::MakeStraightTrajectory(1001, 1.0);
  RpeOptions options;
  options.lengths_m = {10.0};
  const StatusOr<std::vector<RelativeError>> rpe = ComputeRpe(gt, gt, options);
  ASSERT_TRUE(rpe.ok());
  EXPECT_EQ((*rpe)[0].translation_m.count, 920);
  EXPECT_NEAR((*rpe)[0].translation_m.max, 0.0, 1e-12);
}

// Heading drifts at a constant rate while positions are right: the rotation error over a
// sub-trajectory equals the rate times its duration.
TEST(ComputeRpe, ConstantYawDriftGivesRotationErrorProportionalToLength) {
  const io::Trajectory gt = testing::MakeStraightTrajectory(601, 2.0);  // 120 m in 60 s
  constexpr double kRateRadPerS = 0.002;
  io::Trajectory est = gt;
  for (io::StampedPose& pose : est) {
    const double t = NsToSeconds(pose.t_ns);
    pose.T_w_b =
        Pose(Eigen::Quaterniond(Eigen::AngleAxisd(kRateRadPerS * t, Eigen::Vector3d::UnitZ())), pose.T_w_b.p());
  }
  RpeOptions options;
  options.max_length_mismatch = 0.003;
  const StatusOr<std::vector<RelativeError>> rpe = ComputeRpe(gt, est, options);
  ASSERT_TRUE(rpe.ok());
  ASSERT_EQ(rpe->size(), 5u);  // default: 10 ... 50 % of the path
  for (size_t k = 0; k < rpe->size(); ++k) {
    const RelativeError& e = (*rpe)[k];
    EXPECT_NEAR(e.length_m, 0.1 * static_cast<double>(k + 1) * 120.0, 1e-9);
    EXPECT_GT(e.rotation_deg.count, 0);
    const double expected_deg = kRateRadPerS * e.length_m / 2.0 * kRadToDeg;
    EXPECT_NEAR(e.rotation_deg.min, expected_deg, 1e-9);
    EXPECT_NEAR(e.rotation_deg.max, expected_deg, 1e-9);
  }
}

TEST(ComputeRpe, RejectsBadOptionsAndReportsUnspannedLengths) {
  const io::Trajectory gt = testing::MakeStraightTrajectory(11, 1.0);  // 1 m
  RpeOptions options;
  options.lengths_m = {-1.0};
  EXPECT_THAT(ComputeRpe(gt, gt, options).status().message(), HasSubstr("rpe.lengths_m"));
  options.lengths_m = {5.0};
  const StatusOr<std::vector<RelativeError>> rpe = ComputeRpe(gt, gt, options);
  ASSERT_TRUE(rpe.ok());
  EXPECT_EQ((*rpe)[0].translation_m.count, 0);
  EXPECT_TRUE(std::isnan((*rpe)[0].translation_m.mean));
  options = RpeOptions();
  options.max_length_mismatch = 1.5;
  EXPECT_FALSE(options.Validate().ok());
  // A static ground truth has no default lengths.
  const io::Trajectory still(3, io::StampedPose{});
  const StatusOr<std::vector<RelativeError>> none = ComputeRpe(still, still, RpeOptions());
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

}  // namespace
}  // namespace vio::eval

namespace vio::eval {
namespace {

/// rpg_trajectory_evaluation's end-pose search written out literally: scan every later pose and
/// keep the first strictly closest one.
std::vector<std::pair<size_t, size_t>> BruteForceSpans(const io::Trajectory& gt, double length, double mismatch) {
  std::vector<double> d(gt.size(), 0.0);
  for (size_t i = 1; i < gt.size(); ++i) d[i] = d[i - 1] + (gt[i].T_w_b.p() - gt[i - 1].T_w_b.p()).norm();
  std::vector<std::pair<size_t, size_t>> spans;
  for (size_t i = 0; i < gt.size(); ++i) {
    double best_error = mismatch * length;
    long best = -1;
    for (size_t j = i; j < gt.size(); ++j) {
      const double error = std::abs(d[j] - (d[i] + length));
      if (error < best_error) {
        best_error = error;
        best = static_cast<long>(j);
      }
    }
    if (best >= 0) spans.emplace_back(i, static_cast<size_t>(best));
  }
  return spans;
}

// Irregular speed with pauses (repeated distances) and a drifting estimate: the fast search must
// pick exactly the spans of the literal rpg search.
TEST(ComputeRpe, MatchesTheLiteralRpgSearch) {
  io::Trajectory gt = testing::MakeLissajousTrajectory(400);
  for (size_t i = 100; i < gt.size(); ++i) {
    if (i % 37 < 5) gt[i].T_w_b = Pose(gt[i].T_w_b.q(), gt[i - 1].T_w_b.p());  // pause
  }
  io::Trajectory est = gt;
  for (size_t i = 0; i < est.size(); ++i) {
    const double s = 1e-3 * static_cast<double>(i);
    est[i].T_w_b =
        Pose(Eigen::Quaterniond(Eigen::AngleAxisd(s, Eigen::Vector3d(1, 2, 3).normalized())) * est[i].T_w_b.q(),
             est[i].T_w_b.p() * (1.0 + 0.1 * s) + Eigen::Vector3d(0.0, s, 0.0));
  }
  RpeOptions options;
  options.lengths_m = {0.7, 3.0, 9.5};
  const StatusOr<std::vector<RelativeError>> rpe = ComputeRpe(gt, est, options);
  ASSERT_TRUE(rpe.ok());
  for (size_t k = 0; k < options.lengths_m.size(); ++k) {
    std::vector<double> translation;
    std::vector<double> rotation;
    for (const auto& [i, j] : BruteForceSpans(gt, options.lengths_m[k], options.max_length_mismatch)) {
      const Pose gt_rel = gt[i].T_w_b.Inverse() * gt[j].T_w_b;
      const Pose est_rel = est[i].T_w_b.Inverse() * est[j].T_w_b;
      translation.push_back((gt_rel.Inverse() * est_rel).p().norm());
      rotation.push_back(Eigen::AngleAxisd((gt_rel.Inverse() * est_rel).q()).angle() * kRadToDeg);
    }
    const ErrorStatistics expected_t = ComputeStatistics(translation);
    const ErrorStatistics expected_r = ComputeStatistics(rotation);
    const RelativeError& e = (*rpe)[k];
    ASSERT_GT(expected_t.count, 0);
    EXPECT_EQ(e.translation_m.count, expected_t.count) << options.lengths_m[k];
    EXPECT_NEAR(e.translation_m.rmse, expected_t.rmse, 1e-12);
    EXPECT_NEAR(e.translation_m.median, expected_t.median, 1e-12);
    EXPECT_NEAR(e.translation_m.max, expected_t.max, 1e-12);
    EXPECT_NEAR(e.rotation_deg.mean, expected_r.mean, 1e-9);
  }
}

}  // namespace
}  // namespace vio::eval
