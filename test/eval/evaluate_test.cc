// End-to-end evaluation: synthetic transforms, JSON keys, and the real V1_01 OpenVINS estimate
// against figures computed independently with evo.

#include <cmath>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "synthetic_trajectory.h"
#include "test_util.h"
#include "vio/core/so3.h"
#include "vio/eval/evaluate.h"
#include "vio/io/trajectory.h"

namespace vio::eval {
namespace {

using ::testing::HasSubstr;

TEST(EvaluateTrajectory, AlignsAScaledEstimateWithDifferentStampsAndReportsScale) {
  const io::Trajectory gt = testing::MakeLissajousTrajectory(600);
  // The estimate lives in a rotated, shifted, 0.8-scaled world and is stamped 3 ms late.
  Similarity S_e_g;
  S_e_g.T_g_e = Pose(so3::ExpQuaternion(Eigen::Vector3d(0.2, -0.1, 1.0)), Eigen::Vector3d(1.0, 2.0, 3.0));
  S_e_g.scale = 0.8;
  io::Trajectory estimate = S_e_g.Apply(gt);
  for (io::StampedPose& pose : estimate) pose.t_ns += 3'000'000;
  estimate.erase(estimate.begin(), estimate.begin() + 100);

  EvaluationOptions options;
  options.alignment = AlignmentMode::kSim3;
  const StatusOr<EvaluationResult> result = EvaluateTrajectory(gt, estimate, options);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->matched_poses, 500);
  EXPECT_EQ(result->max_abs_dt_ns, 3'000'000);
  EXPECT_LT(result->ate.translation_m.max, 1e-9);
  EXPECT_LT(result->ate.rotation_deg.max, 1e-6);
  EXPECT_NEAR(result->transform.scale, 1.25, 1e-12);
  EXPECT_NEAR(result->sim3_scale, 1.25, 1e-12);
  EXPECT_NEAR(result->scale_error_percent, 25.0, 1e-9);
  ASSERT_EQ(result->rpe.size(), 5u);
  for (const RelativeError& e : result->rpe) {
    EXPECT_GT(e.translation_m.count, 0);
    EXPECT_LT(e.translation_m.max, 1e-9);
  }
  EXPECT_EQ(result->aligned_estimate.size(), estimate.size());

  options.alignment = AlignmentMode::kSe3;
  const StatusOr<EvaluationResult> se3 = EvaluateTrajectory(gt, estimate, options);
  ASSERT_TRUE(se3.ok());
  EXPECT_EQ(se3->transform.scale, 1.0);
  EXPECT_NEAR(se3->sim3_scale, 1.25, 1e-12);  // reported whatever the alignment
  EXPECT_GT(se3->ate.translation_m.rmse, 0.1);
  EXPECT_LT(se3->sim3_ate_rmse_m, 1e-9);  // the whole SE(3) error is the scale's

  options.max_dt_ns = 2'000'000;
  const StatusOr<EvaluationResult> none = EvaluateTrajectory(gt, estimate, options);
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(none.status().message(), HasSubstr("no estimate stamp within 2 ms"));
}

TEST(EvaluateTrajectory, JsonHasUnitsInKeysAndNullForMissingValues) {
  const io::Trajectory gt = testing::MakeLissajousTrajectory(200);
  EvaluationOptions options;
  options.rpe.lengths_m = {1.0, 1000.0};
  const StatusOr<EvaluationResult> result = EvaluateTrajectory(gt, gt, options);
  ASSERT_TRUE(result.ok());
  const io::Json json = ToJson(*result);
  for (const char* key : {"ate_rmse_m", "ate_mean_m", "ate_median_m", "ate_std_m", "ate_min_m", "ate_max_m",
                          "ate_rot_rmse_deg", "matched_poses", "alignment", "scale", "sim3_scale",
                          "scale_error_percent", "sim3_ate_rmse_m", "path_length_m", "alignment_transform", "rpe"}) {
    EXPECT_NE(json.Find(key), nullptr) << key;
  }
  const std::string text = json.Dump();
  EXPECT_THAT(text, HasSubstr("\"alignment\": \"se3\""));
  EXPECT_THAT(text, HasSubstr("\"matched_poses\": 200"));
  EXPECT_THAT(text, HasSubstr("\"length_m\": 1000,\n      \"pairs\": 0,\n      \"trans_rmse_m\": null"));
  EXPECT_THAT(FormatReport(*result), HasSubstr("ATE translation [m]"));
}

TEST(EvaluateTrajectory, RejectsEmptyInputsAndBadOptions) {
  const io::Trajectory gt = testing::MakeLissajousTrajectory(10);
  EXPECT_FALSE(EvaluateTrajectory({}, gt, EvaluationOptions()).ok());
  EXPECT_FALSE(EvaluateTrajectory(gt, {}, EvaluationOptions()).ok());
  EvaluationOptions options;
  options.max_dt_ns = -1;
  EXPECT_THAT(EvaluateTrajectory(gt, gt, options).status().message(), HasSubstr("max_dt_ns"));
}

class ReferenceEstimate : public ::testing::Test {
 protected:
  void SetUp() override {
    VIO_SKIP_WITHOUT_SHARED_DATA();
    const std::string dir = test::SharedDataDir() + "/reference_estimates/";
    StatusOr<io::Trajectory> gt = io::ReadTrajectory(dir + "V101_gt.txt");
    StatusOr<io::Trajectory> estimate = io::ReadTrajectory(dir + "V101_openvins.txt");
    ASSERT_TRUE(gt.ok()) << gt.status().message();
    ASSERT_TRUE(estimate.ok()) << estimate.status().message();
    groundtruth_ = std::move(*gt);
    estimate_ = std::move(*estimate);
  }

  EvaluationResult Evaluate(AlignmentMode mode) const {
    EvaluationOptions options;
    options.alignment = mode;
    StatusOr<EvaluationResult> result = EvaluateTrajectory(groundtruth_, estimate_, options);
    EXPECT_TRUE(result.ok()) << result.status().message();
    return result.ok() ? std::move(*result) : EvaluationResult();
  }

  io::Trajectory groundtruth_;
  io::Trajectory estimate_;
};

// Reference figures from /work/shared/data/README.md, computed with evo 1.38.1 (not with this
// code): `evo_ape tum V101_gt.txt V101_openvins.txt -a` gives rmse 0.052102, mean 0.047083,
// median 0.042658, max 0.124886, min 0.014037, std 0.022312 over 2760 pairs; with -s (Sim3)
// rmse 0.051553 and scale 1.0041. evo prints 6 decimals, hence the 1e-6 tolerances (the brief
// requires the RMSE within 1e-4).
TEST_F(ReferenceEstimate, Se3AteMatchesEvo) {
  const EvaluationResult result = Evaluate(AlignmentMode::kSe3);
  EXPECT_EQ(result.matched_poses, 2760);
  EXPECT_LE(result.max_abs_dt_ns, 1000);  // stamps agree up to the TUM files' printing
  const ErrorStatistics& ate = result.ate.translation_m;
  EXPECT_NEAR(ate.rmse, 0.052102, 1e-4);
  EXPECT_NEAR(ate.rmse, 0.052102, 1e-6);
  EXPECT_NEAR(ate.mean, 0.047083, 1e-6);
  EXPECT_NEAR(ate.median, 0.042658, 1e-6);
  EXPECT_NEAR(ate.max, 0.124886, 1e-6);
  EXPECT_NEAR(ate.min, 0.014037, 1e-6);
  EXPECT_NEAR(ate.std, 0.022312, 1e-6);
}

TEST_F(ReferenceEstimate, Sim3AteAndScaleMatchEvo) {
  const EvaluationResult result = Evaluate(AlignmentMode::kSim3);
  EXPECT_EQ(result.matched_poses, 2760);
  EXPECT_NEAR(result.ate.translation_m.rmse, 0.051553, 1e-6);
  EXPECT_NEAR(result.transform.scale, 1.0041, 5e-5);
  EXPECT_NEAR(result.scale_error_percent, 0.41, 5e-3);
}

// The euroc_micro ground-truth CSV is the same vicon2gt trajectory as V101_gt.txt in EuRoC columns
// (stamps within 256 ns): the EuRoC reader path must give evo's figure as well.
TEST_F(ReferenceEstimate, EurocCsvGroundTruthGivesTheSameAte) {
  const StatusOr<io::Trajectory> gt_csv =
      io::ReadTrajectory(test::SharedDataDir() + "/euroc_micro/mav0/state_groundtruth_estimate0/data.csv");
  ASSERT_TRUE(gt_csv.ok()) << gt_csv.status().message();
  const StatusOr<EvaluationResult> result = EvaluateTrajectory(*gt_csv, estimate_, EvaluationOptions());
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->matched_poses, 2760);
  EXPECT_NEAR(result->ate.translation_m.rmse, 0.052102, 1e-5);
}

// README: 2.70 m without alignment; posyaw lies between none and se3 since VIO's roll and pitch
// are observable (gravity) and its yaw and position are not.
TEST_F(ReferenceEstimate, OtherAlignmentsAreOrdered) {
  const double none = Evaluate(AlignmentMode::kNone).ate.translation_m.rmse;
  const double posyaw = Evaluate(AlignmentMode::kPosYaw).ate.translation_m.rmse;
  EXPECT_NEAR(none, 2.70, 5e-3);
  EXPECT_GT(posyaw, 0.052102);
  EXPECT_LT(posyaw, 0.2);
}

}  // namespace
}  // namespace vio::eval
