// FeatureTracker on the real EuRoC V1_01 slice (cam0 and cam1), checked against groundtruth.
//
// The MAV hovers in this slice (2 mm net motion, at most ~0.1 deg rotation between frames), so the
// baseline between consecutive frames is a few tenths of a millimetre: the epipolar distance is
// then measured against a line whose direction follows a noisy baseline. The rotation-only error
// (older bearings rotated by the groundtruth rotation) is checked too: for such a baseline it is the
// more telling figure.

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_util.h"
#include "vio/core/pose_interpolation.h"
#include "vio/frontend/feature_tracker.h"
#include "vio/frontend/track_evaluation.h"
#include "vio/io/euroc.h"

namespace vio {
namespace {

struct SequenceResult {
  TrackSequenceSummary summary;
  double identity_rotation_error_px_median = 0.0;  ///< Same tracks, but assuming no rotation.
  int frames_listed = 0;
};

SequenceResult RunCamera(int camera_index) {
  SequenceResult result;
  io::EurocOpenOptions open;
  open.mode = io::ReadMode::kLenient;
  open.cameras = {camera_index};
  auto dataset = io::EurocDataset::Open(test::SharedDataDir() + "/euroc_micro", open);
  EXPECT_TRUE(dataset.ok()) << dataset.status().message();
  if (!dataset.ok()) return result;
  const CameraCalibration& calibration = dataset->calibration().cameras.at(0);
  auto camera = calibration.MakeModel();
  EXPECT_TRUE(camera.ok()) << camera.status().message();
  if (!camera.ok()) return result;
  auto tracker = FeatureTracker::Create(FrontendOptions(), **camera);
  EXPECT_TRUE(tracker.ok()) << tracker.status().message();
  if (!tracker.ok()) return result;

  std::vector<double> gt_times;
  std::vector<Pose> gt_poses;
  for (const auto& gt : dataset->groundtruth()) {
    gt_times.push_back(NsToSeconds(gt.t_ns));
    gt_poses.emplace_back(gt.q_w_b, gt.p_w_b);
  }
  TrackSequenceStats stats(**camera);
  TrackSequenceStats no_rotation(**camera);
  const auto& images = dataset->images(0);
  result.frames_listed = static_cast<int>(images.size());
  for (const auto& record : images) {
    const cv::Mat image = cv::imread(record.path, cv::IMREAD_UNCHANGED);
    const double t = NsToSeconds(record.t_ns);
    auto frame = tracker->Process(t, image);
    EXPECT_TRUE(frame.ok()) << record.path << ": " << frame.status().message();
    if (!frame.ok()) continue;
    const auto T_w_b = InterpolatePose(gt_times, gt_poses, CameraToImuTime(t, calibration.td));
    EXPECT_TRUE(T_w_b.has_value()) << "no groundtruth at " << record.t_ns;
    if (!T_w_b) continue;
    stats.Add(*frame, *T_w_b * calibration.T_b_c);
    // Baseline for the rotation figure: a tracker that explained nothing would score this.
    no_rotation.Add(*frame, Pose(Eigen::Quaterniond::Identity(), T_w_b->p()));
  }
  result.summary = stats.Summary();
  result.identity_rotation_error_px_median = no_rotation.Summary().rotation_only_error_px_median.value_or(-1.0);
  return result;
}

class EurocTracking : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override { VIO_SKIP_WITHOUT_SHARED_DATA(); }
};

TEST_P(EurocTracking, TracksAreLongCleanAndAgreeWithGroundtruth) {
  const SequenceResult r = RunCamera(GetParam());
  const TrackSequenceSummary& s = r.summary;
  // cam1 lists 99 frames of which 95 have images (the lenient reader drops the rest).
  EXPECT_EQ(s.frames, 95);
  EXPECT_EQ(r.frames_listed, 95);
  const FrontendOptions defaults;
  EXPECT_GE(s.features_per_frame_mean, 140.0);
  EXPECT_LE(s.features_per_frame_mean, defaults.max_features);
  // A hovering camera keeps most tracks for the whole 95 frames. The median counts every track
  // once, so a few spots that are re-detected and lost again (cam1) pull it below the mean.
  EXPECT_GT(s.track_length_median, 15.0);
  EXPECT_GT(s.track_length_mean, 30.0);
  EXPECT_LT(s.ransac_reject_ratio, 0.02);
  ASSERT_TRUE(s.epipolar_error_px_median.has_value());
  ASSERT_TRUE(s.rotation_only_error_px_median.has_value());
  EXPECT_LT(*s.epipolar_error_px_median, 0.5);
  EXPECT_LT(*s.rotation_only_error_px_median, 0.5);
  ASSERT_TRUE(s.baseline_m_median.has_value());
  EXPECT_LT(*s.baseline_m_median, 2e-3);
  // The groundtruth rotation explains the motion better than no rotation at all.
  EXPECT_LT(*s.rotation_only_error_px_median, r.identity_rotation_error_px_median);
  std::printf(
      "cam%d: %d frames, %.1f features/frame, track length mean %.1f median %.1f, ransac reject %.4f, "
      "fb reject %.4f, epipolar median %.3f px p95 %.3f px, rotation-only median %.3f px (identity %.3f), "
      "baseline median %.2e m\n",
      GetParam(), s.frames, s.features_per_frame_mean, s.track_length_mean, s.track_length_median,
      s.ransac_reject_ratio, s.fb_reject_ratio, *s.epipolar_error_px_median, s.epipolar_error_px_p95.value_or(-1),
      *s.rotation_only_error_px_median, r.identity_rotation_error_px_median, *s.baseline_m_median);
  RecordProperty("features_per_frame_mean", std::to_string(s.features_per_frame_mean));
  RecordProperty("track_length_median", std::to_string(s.track_length_median));
  RecordProperty("epipolar_error_px_median", std::to_string(*s.epipolar_error_px_median));
  RecordProperty("rotation_only_error_px_median", std::to_string(*s.rotation_only_error_px_median));
}

INSTANTIATE_TEST_SUITE_P(Cameras, EurocTracking, ::testing::Values(0, 1),
                         [](const ::testing::TestParamInfo<int>& param) {
                           return "cam" + std::to_string(param.param);
                         });

}  // namespace
}  // namespace vio
