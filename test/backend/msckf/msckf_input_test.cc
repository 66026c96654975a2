// The MSCKF's input checks and failure policy: bad frames are rejected with a Status and change
// nothing; a run without features ends in kFailed (too few tracks) with a message, never a NaN
// state; Reset() allows a new Start().

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "msckf_fixture.h"
#include "vio/msckf/msckf.h"

namespace vio {
namespace {

using msckf_test::Fixture;

Fixture Make() { return msckf_test::MakeFixture(msckf_test::ShortCircleScenario()); }

MsckfEstimator MakeFilter(const Fixture& f) {
  MsckfSensors sensors;
  sensors.cameras = {f.sequence.truth.cameras[0]};
  sensors.imu_noise = f.sequence.truth.imu.noise;
  return std::move(MsckfEstimator::Create(MsckfOptions(), sensors)).value();
}

/// The first frame after the hand-off.
size_t FirstAfterHandoff(const Fixture& f) {
  size_t i = 0;
  while (f.frames[i].t <= f.handoff.keyframes.back().t_cam) ++i;
  return i;
}

TEST(MsckfInput, BadOptionsAndSensorsAreRejected) {
  const Fixture f = Make();
  MsckfOptions bad;
  bad.chi2_probability = 1.5;
  MsckfSensors sensors;
  sensors.cameras = {f.sequence.truth.cameras[0]};
  StatusOr<MsckfEstimator> r = MsckfEstimator::Create(bad, sensors);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("msckf.chi2_probability"), std::string::npos) << r.status().message();
  sensors.cameras.clear();
  EXPECT_FALSE(MsckfEstimator::Create(MsckfOptions(), sensors).ok());
}

TEST(MsckfInput, BadFramesAreRejectedAndChangeNothing) {
  const Fixture f = Make();
  MsckfEstimator filter = MakeFilter(f);
  ASSERT_TRUE(filter.Start(f.handoff, f.frames, f.imu).ok());
  ASSERT_EQ(filter.status(), EstimatorStatus::kTracking);
  const MsckfSnapshot before = *filter.Snapshot();
  const size_t next = FirstAfterHandoff(f);

  TrackedFrame nan_pixel = f.frames[next];
  nan_pixel.features[0].pixel.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(filter.AddFrame(nan_pixel, f.imu).ok());
  TrackedFrame wrong_camera = f.frames[next];
  wrong_camera.camera = 3;
  EXPECT_FALSE(filter.AddFrame(wrong_camera, f.imu).ok());
  TrackedFrame old = f.frames[next - 3];  // before the newest clone
  EXPECT_FALSE(filter.AddFrame(old, f.imu).ok());
  ImuBuffer short_imu;
  for (const ImuSample& s : f.imu) {
    if (s.t <= f.handoff.keyframes.back().t_cam + f.handoff.td + 0.01) CHECK(short_imu.Add(s).ok());
  }
  const StatusOr<EstimatorFrameOutput> not_yet = filter.AddFrame(f.frames[next + 2], short_imu);
  ASSERT_FALSE(not_yet.ok());
  EXPECT_EQ(not_yet.status().code(), StatusCode::kUnavailable);

  EXPECT_EQ(filter.status(), EstimatorStatus::kTracking);
  const MsckfSnapshot after = *filter.Snapshot();
  EXPECT_EQ(after.t_imu, before.t_imu);
  EXPECT_EQ(after.num_clones, before.num_clones);
  EXPECT_EQ((after.T_w_b.p() - before.T_w_b.p()).norm(), 0.0);
  // The good frame is then accepted.
  const StatusOr<EstimatorFrameOutput> good = filter.AddFrame(f.frames[next], f.imu);
  ASSERT_TRUE(good.ok()) << good.status().message();
  ASSERT_TRUE(good->pose_covariance.has_value());
  EXPECT_EQ(good->cameras.size(), 1u);
  EXPECT_TRUE(good->cameras[0].intrinsics.has_value());
}

TEST(MsckfInput, NoFeaturesForTooLongFailsCleanlyAndResetRestarts) {
  const Fixture f = Make();
  MsckfEstimator filter = MakeFilter(f);
  ASSERT_TRUE(filter.Start(f.handoff, f.frames, f.imu).ok());
  const int limit = MsckfOptions().max_frames_without_update;
  Status last = Status::Ok();
  int added = 0;
  for (size_t i = FirstAfterHandoff(f); i < f.frames.size() && filter.status() == EstimatorStatus::kTracking; ++i) {
    TrackedFrame empty = f.frames[i];
    empty.features.clear();
    StatusOr<EstimatorFrameOutput> out = filter.AddFrame(empty, f.imu);
    if (out.ok()) {
      ++added;
      EXPECT_TRUE(out->T_w_b.p().allFinite());
    } else {
      last = out.status();
    }
  }
  EXPECT_EQ(filter.status(), EstimatorStatus::kFailed);
  EXPECT_EQ(filter.failure(), EstimatorFailure::kTooFewTracks);
  // The first empty frame still updates with the tracks it ends; then `limit` frames without an
  // update are tolerated and the next one fails.
  EXPECT_EQ(added, limit + 1);
  EXPECT_EQ(last.code(), StatusCode::kFailed);
  EXPECT_NE(filter.failure_message().find("too_few_tracks"), std::string::npos) << filter.failure_message();
  EXPECT_FALSE(filter.propagated().has_value());
  EXPECT_FALSE(filter.AddFrame(f.frames.back(), f.imu).ok());
  filter.Reset();
  EXPECT_EQ(filter.status(), EstimatorStatus::kNotStarted);
  ASSERT_TRUE(filter.Start(f.handoff, f.frames, f.imu).ok());
  EXPECT_EQ(filter.status(), EstimatorStatus::kTracking);
  EXPECT_TRUE(filter.propagated().has_value());
}

}  // namespace
}  // namespace vio
