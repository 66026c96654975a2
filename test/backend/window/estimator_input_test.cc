// The sliding-window estimator's input handling and failure policy on a short simulated circle:
// bad samples and frames are rejected without changing the state, featureless and dropped
// frames are absorbed, an IMU gap fails the estimator, and Reset() + Start() recovers.

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "sim_run.h"
#include "vio/core/imu_buffer.h"

namespace vio {
namespace {

struct Data {
  sim::SimulatedSequence sequence;
  std::vector<TrackedFrame> frames;
  std::vector<ImuSample> imu;
};

const Data& ShortCircle() {
  static const Data* data = [] {
    sim::Scenario scenario = sim::HuangCircleScenario(/*td_s=*/0.02, /*seed=*/5);
    scenario.trajectory.circle.duration_s = 8.0;
    scenario.trajectory.circle.laps = 0.4;
    scenario.features.max_per_frame = 120;
    StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario);
    CHECK(seq.ok()) << seq.status().message();
    auto* d = new Data{std::move(seq).value(), {}, {}};
    d->frames = estimator_bench::TrackedFrames(d->sequence);
    d->imu = d->sequence.ImuSamples();
    return d;
  }();
  return *data;
}

class EstimatorInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    EstimatorSensors sensors;
    sensors.cameras = {data().sequence.truth.cameras[0]};
    sensors.imu_noise = data().sequence.truth.imu.noise;
    StatusOr<SlidingWindowEstimator> e = SlidingWindowEstimator::Create(options_, sensors);
    ASSERT_TRUE(e.ok()) << e.status().message();
    estimator_.emplace(std::move(e).value());
  }

  static const Data& data() { return ShortCircle(); }

  /// Starts from a truth hand-off at `start_s` and returns the index of the first frame after it.
  size_t StartAt(double start_s, estimator_bench::SimRunOptions o = {}) {
    o.start_s = start_s;
    const InitEstimate handoff = estimator_bench::TruthHandoff(data().sequence, data().frames, o);
    FeedImuUntil(handoff.keyframes.back().t_cam + handoff.td + 0.01);
    const Status s = estimator_->Start(handoff, data().frames, imu_);
    EXPECT_TRUE(s.ok()) << s.message();
    size_t i = 0;
    while (data().frames[i].t <= handoff.keyframes.back().t_cam) ++i;
    return i;
  }

  /// A hand-off with the true calibration, so that the states stay close to the truth.
  static estimator_bench::SimRunOptions ExactCalibration() {
    estimator_bench::SimRunOptions exact;
    exact.extrinsic_rotation_error_deg = 0.0;
    exact.extrinsic_translation_error_m = 0.0;
    exact.td_error_s = 0.0;
    return exact;
  }

  void FeedImuUntil(double t) {
    while (next_imu_ < data().imu.size() && data().imu[next_imu_].t <= t) {
      ASSERT_TRUE(imu_.Add(data().imu[next_imu_++]).ok());
    }
    estimator_->Propagate(imu_);
  }
  void SkipImuUntil(double t) {
    while (next_imu_ < data().imu.size() && data().imu[next_imu_].t <= t) ++next_imu_;
  }

  StatusOr<EstimatorFrameOutput> Feed(const TrackedFrame& frame) {
    FeedImuUntil(estimator_->RequiredImuTime(0, frame.t) + 0.01);
    return estimator_->AddFrame(frame, imu_);
  }

  /// Feeds frames [first, first + count) and expects each to be accepted.
  void FeedFrames(size_t first, size_t count) {
    for (size_t i = first; i < first + count; ++i) {
      const StatusOr<EstimatorFrameOutput> out = Feed(data().frames[i]);
      ASSERT_TRUE(out.ok()) << "frame " << i << ": " << out.status().message();
    }
  }

  BackendOptions options_ = estimator_bench::DeterministicOptions();
  std::optional<SlidingWindowEstimator> estimator_;
  size_t next_imu_ = 0;
  /// The IMU the test owns and gives the estimator.
  ImuBuffer imu_;
};

TEST(EstimatorCreate, RejectsBadOptionsAndSensors) {
  BackendOptions options;
  options.estimator.window_size = 2;
  const auto bad_window = SlidingWindowEstimator::Create(options, EstimatorSensors());
  ASSERT_FALSE(bad_window.ok());
  EXPECT_NE(bad_window.status().message().find("window_size"), std::string::npos) << bad_window.status().message();

  // No camera (there is no default focal length), and a second camera (the window is monocular).
  const auto no_camera = SlidingWindowEstimator::Create(BackendOptions(), EstimatorSensors());
  ASSERT_FALSE(no_camera.ok());
  EXPECT_NE(no_camera.status().message().find("cameras is empty"), std::string::npos) << no_camera.status().message();
  EstimatorSensors stereo;
  stereo.cameras = {ShortCircle().sequence.truth.cameras[0], ShortCircle().sequence.truth.cameras[0]};
  const auto two_cameras = SlidingWindowEstimator::Create(BackendOptions(), stereo);
  ASSERT_FALSE(two_cameras.ok());
  EXPECT_NE(two_cameras.status().message().find("holds 2 cameras"), std::string::npos)
      << two_cameras.status().message();
  CameraCalibration bad_focal = ShortCircle().sequence.truth.cameras[0];
  bad_focal.params[0] = 0.0;
  EstimatorSensors bad;
  bad.cameras = {bad_focal};
  EXPECT_FALSE(SlidingWindowEstimator::Create(BackendOptions(), bad).ok());
}

TEST_F(EstimatorInputTest, FramesBeforeStartAndDoubleStartAreErrors) {
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kNotStarted);
  EXPECT_FALSE(estimator_->AddFrame(data().frames[10], imu_).ok());
  EXPECT_FALSE(estimator_->propagated().has_value());
  StartAt(1.0);
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
  estimator_bench::SimRunOptions o;
  const Status again =
      estimator_->Start(estimator_bench::TruthHandoff(data().sequence, data().frames, o), data().frames, imu_);
  EXPECT_FALSE(again.ok());
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
}

TEST_F(EstimatorInputTest, StartWithoutImuCoverageIsAnError) {
  estimator_bench::SimRunOptions o;
  const InitEstimate handoff = estimator_bench::TruthHandoff(data().sequence, data().frames, o);
  FeedImuUntil(handoff.keyframes.front().t_cam);  // not up to the last keyframe
  EXPECT_FALSE(estimator_->Start(handoff, data().frames, imu_).ok());
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kNotStarted);
}

TEST_F(EstimatorInputTest, NonFiniteAndOutOfOrderImuSamplesAreRejected) {
  size_t i = StartAt(1.0);
  FeedFrames(i, 5);
  i += 5;
  // The estimator reads the caller's buffer, which refuses them (imu_buffer_test has the details).
  ImuSample nan_sample = data().imu[next_imu_];
  nan_sample.gyro.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(imu_.Add(nan_sample).ok());
  ImuSample inf_time = data().imu[next_imu_];
  inf_time.t = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(imu_.Add(inf_time).ok());
  ImuSample old_sample = data().imu[next_imu_ - 3];
  EXPECT_FALSE(imu_.Add(old_sample).ok());
  estimator_->Propagate(imu_);
  // Nothing changed: the following frames are processed normally.
  FeedFrames(i, 10);
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
  ASSERT_TRUE(estimator_->propagated().has_value());
  EXPECT_TRUE(estimator_->propagated()->state.p_w_b.allFinite());
}

TEST_F(EstimatorInputTest, BadFramesAreRejectedAndChangeNothing) {
  size_t i = StartAt(1.0);
  FeedFrames(i, 5);
  i += 5;
  // Out of order: the previous frame again.
  EXPECT_FALSE(estimator_->AddFrame(data().frames[i - 1], imu_).ok());
  // IMU not there yet: rejected, and accepted once it arrives.
  const StatusOr<EstimatorFrameOutput> early = estimator_->AddFrame(data().frames[i], imu_);
  EXPECT_FALSE(early.ok());
  EXPECT_NE(early.status().message().find("IMU"), std::string::npos) << early.status().message();
  // Non-finite feature, and ids out of order.
  TrackedFrame nan_frame = data().frames[i];
  nan_frame.features[3].normalized.y() = std::numeric_limits<double>::quiet_NaN();
  FeedImuUntil(estimator_->RequiredImuTime(0, nan_frame.t) + 0.01);
  EXPECT_FALSE(estimator_->AddFrame(nan_frame, imu_).ok());
  TrackedFrame unordered = data().frames[i];
  std::swap(unordered.features[0], unordered.features[1]);
  EXPECT_FALSE(estimator_->AddFrame(unordered, imu_).ok());
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
  FeedFrames(i, 10);
}

// Runs the frames after a hand-off at 1 s up to `last`, with frame `empty` stripped of its
// features and the frames in `dropped` left out; returns the final output.
EstimatorFrameOutput RunWithDisruptions(const BackendOptions& options, size_t empty, const std::vector<size_t>& dropped,
                                        size_t last) {
  const Data& d = ShortCircle();
  EstimatorSensors sensors;
  sensors.cameras = {d.sequence.truth.cameras[0]};
  sensors.imu_noise = d.sequence.truth.imu.noise;
  SlidingWindowEstimator estimator = SlidingWindowEstimator::Create(options, sensors).value();
  estimator_bench::SimRunOptions o;
  o.start_s = 1.0;
  const InitEstimate handoff = estimator_bench::TruthHandoff(d.sequence, d.frames, o);
  size_t next_imu = 0;
  ImuBuffer imu;
  auto feed_imu = [&](double t) {
    while (next_imu < d.imu.size() && d.imu[next_imu].t <= t) CHECK(imu.Add(d.imu[next_imu++]).ok());
  };
  feed_imu(handoff.keyframes.back().t_cam + handoff.td + 0.01);
  CHECK(estimator.Start(handoff, d.frames, imu).ok());
  EstimatorFrameOutput out;
  for (size_t i = 0; i <= last; ++i) {
    if (d.frames[i].t <= handoff.keyframes.back().t_cam) continue;
    if (std::find(dropped.begin(), dropped.end(), i) != dropped.end()) continue;
    TrackedFrame frame = d.frames[i];
    if (i == empty) frame.features.clear();
    feed_imu(estimator.RequiredImuTime(0, frame.t) + 0.01);
    const StatusOr<EstimatorFrameOutput> result = estimator.AddFrame(frame, imu);
    EXPECT_TRUE(result.ok()) << "frame " << i << ": " << result.status().message();
    if (!result.ok()) break;
    out = *result;
  }
  return out;
}

TEST_F(EstimatorInputTest, FrameWithoutFeaturesAndDroppedFramesAreAbsorbed) {
  const size_t i = StartAt(1.0) + 12;
  FeedFrames(i - 12, 12);
  TrackedFrame empty = data().frames[i];
  empty.features.clear();
  const StatusOr<EstimatorFrameOutput> out = Feed(empty);
  ASSERT_TRUE(out.ok()) << out.status().message();
  // The featureless frame carries only IMU: it is merged into the next one.
  const StatusOr<EstimatorFrameOutput> next = Feed(data().frames[i + 1]);
  ASSERT_TRUE(next.ok()) << next.status().message();
  EXPECT_EQ(next->marginalization, MarginalizationKind::kSecondNewest);

  // A featureless frame and three dropped frames change the estimate 20 frames later by little
  // against an undisturbed run, and cost no accuracy. Measured: the runs differ by 0.038 m, their
  // position errors are 0.095 m (reference) and 0.077 m (disturbed); 0.049 m and 0.033 m in
  // another noise draw.
  const EstimatorFrameOutput reference = RunWithDisruptions(options_, /*empty=*/0, {}, i + 25);
  const EstimatorFrameOutput disturbed = RunWithDisruptions(options_, i, {i + 2, i + 3, i + 4}, i + 25);
  ASSERT_EQ(disturbed.t_cam, reference.t_cam);
  EXPECT_LT((disturbed.T_w_b.p() - reference.T_w_b.p()).norm(), 0.06);
  auto position_error = [&](const EstimatorFrameOutput& o) {
    return (o.T_w_b.p() - data().sequence.trajectory->Evaluate(o.t_imu).T_w_b.p()).norm();
  };
  EXPECT_LT(position_error(disturbed), position_error(reference) + 0.03);
  // td is still converging here (handed over 20 ms off): the undisturbed run ends 11.4 ms off here
  // and 0.6 ms off in another noise draw, so only its accuracy is compared.
  const double td_true = data().sequence.truth.cameras[0].td;
  EXPECT_LT(std::abs(disturbed.camera0().td - td_true), std::abs(reference.camera0().td - td_true) + 5e-3);
}

// A second without images (the IMU continuing) after which the frontend restarts its tracks (new
// feature ids, as FeatureTracker does beyond max_frame_gap_s): the estimator bridges it on the IMU
// and rebuilds its structure from the new tracks without failing. Until session 14 the motion-only
// mode merged every new frame into the next before the new tracks reached min_observations, and
// failed as too_few_tracks four frames after the gap.
TEST_F(EstimatorInputTest, OneSecondWithoutFramesAndRestartedTracksKeepTracking) {
  ASSERT_TRUE(options_.estimator.motion_only_non_keyframes);
  // The circle moves 20 px per frame, which makes every frame a keyframe; the slow flight where
  // frames are merged (V1_02's fault table) is this parallax threshold out of reach.
  options_.estimator.keyframe_parallax_px = 1000.0;
  SetUp();
  size_t i = StartAt(1.0, ExactCalibration());
  FeedFrames(i, 20);
  i += 40;  // frames i-20 .. i-1 (1 s) never come
  constexpr FeatureId kRestartedIds = 1000000;
  for (size_t k = i; k < i + 40; ++k) {
    TrackedFrame frame = data().frames[k];
    for (FeatureObservation& f : frame.features) f.id += kRestartedIds;
    const StatusOr<EstimatorFrameOutput> out = Feed(frame);
    ASSERT_TRUE(out.ok()) << "frame " << k - i << " after the gap: " << out.status().message();
  }
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
}

TEST_F(EstimatorInputTest, FrameAheadOfTheImuIsUnavailableAndChangesNothing) {
  const size_t i = StartAt(1.0);
  // The IMU reaches only just past the hand-off: a frame 1 s later has to wait for its IMU.
  const StatusOr<EstimatorFrameOutput> early = estimator_->AddFrame(data().frames[i + 20], imu_);
  ASSERT_FALSE(early.ok());
  EXPECT_EQ(early.status().code(), StatusCode::kUnavailable) << early.status().message();
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
  const StatusOr<EstimatorFrameOutput> later = Feed(data().frames[i + 20]);
  EXPECT_TRUE(later.ok()) << later.status().message();
}

TEST_F(EstimatorInputTest, ImuGapFailsAndResetThenStartRecovers) {
  size_t i = StartAt(1.0);
  FeedFrames(i, 10);
  i += 10;
  // No IMU for 0.7 s (14 frame periods), longer than max_bridged_imu_gap_s.
  ASSERT_LT(EstimatorOptions().max_bridged_imu_gap_s, 0.7);
  SkipImuUntil(data().frames[i].t + 0.7);
  const StatusOr<EstimatorFrameOutput> gap = Feed(data().frames[i + 14]);
  EXPECT_FALSE(gap.ok());
  EXPECT_EQ(gap.status().code(), StatusCode::kFailed) << gap.status().message();
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kFailed);
  EXPECT_EQ(estimator_->failure(), EstimatorFailure::kImuGap);
  EXPECT_NE(estimator_->failure_message().find("imu_gap"), std::string::npos) << estimator_->failure_message();
  EXPECT_FALSE(estimator_->propagated().has_value());
  EXPECT_FALSE(Feed(data().frames[i + 15]).ok());

  estimator_->Reset();
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kNotStarted);
  EXPECT_EQ(estimator_->failure(), EstimatorFailure::kNone);
  EXPECT_TRUE(estimator_->failure_message().empty());
  imu_.Clear();  // the caller starts its IMU over for the new hand-off, past the gap
  next_imu_ = 0;
  SkipImuUntil(2.9);
  const size_t j = StartAt(3.0);
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
  FeedFrames(j, 20);
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
}

// A gap within max_bridged_imu_gap_s is bridged: the frame after it and the next ones are taken.
TEST_F(EstimatorInputTest, ImuGapWithinTheBridgedBoundKeepsTracking) {
  size_t i = StartAt(1.0);
  FeedFrames(i, 10);
  i += 10;
  // No IMU for about 0.3 s (six frame periods).
  SkipImuUntil(data().frames[i].t + 0.3);
  const StatusOr<EstimatorFrameOutput> after = Feed(data().frames[i + 6]);
  ASSERT_TRUE(after.ok()) << after.status().message();
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
  FeedFrames(i + 7, 10);
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kTracking);
}

TEST_F(EstimatorInputTest, FeaturelessFramesInARowFailWithTooFewTracks) {
  size_t i = StartAt(1.0);
  FeedFrames(i, 5);
  i += 5;
  Status last = Status::Ok();
  for (int k = 0; k <= options_.estimator.max_weak_frames; ++k) {
    TrackedFrame empty = data().frames[i + k];
    empty.features.clear();
    const StatusOr<EstimatorFrameOutput> out = Feed(empty);
    last = out.status();
    if (k < options_.estimator.max_weak_frames) {
      EXPECT_TRUE(out.ok()) << out.status().message();
    }
  }
  EXPECT_FALSE(last.ok());
  EXPECT_EQ(estimator_->status(), EstimatorStatus::kFailed);
  EXPECT_EQ(estimator_->failure(), EstimatorFailure::kTooFewTracks);
}

// The plausibility bounds fail the estimator with their reason (bounds set below what the
// simulated motion and biases need: |bg0| = 0.085 rad/s, 1.3 m/s).
TEST(EstimatorFailure, BiasAndJumpBoundsFailWithTheirReason) {
  struct Case {
    EstimatorFailure expected;
    void (*tighten)(EstimatorOptions*);
  };
  const Case cases[] = {
      {EstimatorFailure::kBiasImplausible, [](EstimatorOptions* o) { o->max_gyro_bias = 0.01; }},
      {EstimatorFailure::kStateJump, [](EstimatorOptions* o) { o->max_position_jump_m = 1e-6; }},
  };
  const Data& d = ShortCircle();
  for (const Case& c : cases) {
    BackendOptions options = estimator_bench::DeterministicOptions();
    c.tighten(&options.estimator);
    EstimatorSensors sensors;
    sensors.cameras = {d.sequence.truth.cameras[0]};
    sensors.imu_noise = d.sequence.truth.imu.noise;
    SlidingWindowEstimator estimator = SlidingWindowEstimator::Create(options, sensors).value();
    const estimator_bench::SimRun run = estimator_bench::RunEstimator(
        &estimator, d.sequence, d.frames, estimator_bench::TruthHandoff(d.sequence, d.frames, {}));
    EXPECT_EQ(run.final_status, EstimatorStatus::kFailed);
    EXPECT_EQ(estimator.failure(), c.expected) << estimator.failure_message();
    EXPECT_NE(run.last_error.find(ToString(c.expected)), std::string::npos) << run.last_error;
  }
}

TEST_F(EstimatorInputTest, PropagatedStateFollowsTheImu) {
  size_t i = StartAt(1.0, ExactCalibration());
  FeedFrames(i, 9);
  const StatusOr<EstimatorFrameOutput> newest = Feed(data().frames[i + 9]);
  ASSERT_TRUE(newest.ok()) << newest.status().message();
  i += 10;
  // Half a frame period of IMU beyond the newest state.
  FeedImuUntil(estimator_->RequiredImuTime(0, data().frames[i].t) - 0.025);
  ASSERT_TRUE(estimator_->propagated().has_value());
  const PropagatedState& p = *estimator_->propagated();
  EXPECT_DOUBLE_EQ(p.t_imu, data().imu[next_imu_ - 1].t);
  const sim::TrajectoryState truth = data().sequence.trajectory->Evaluate(p.t_imu);
  const sim::TrajectoryState truth_newest = data().sequence.trajectory->Evaluate(newest->t_imu);
  const double position_error = (p.state.p_w_b - truth.T_w_b.p()).norm();
  const double velocity_error = (p.state.v_w_b - truth.v_w_b).norm();
  const double rotation_error = so3::AngularDistance(p.state.q_w_b, truth.T_w_b.q());
  // Propagating 25 ms adds little to the newest state's own error. That error itself varies with the
  // noise draw on this short, weakly exciting circle (rotation 0.16 deg here, 0.93 deg in the draw
  // aarch64 made before the simulator's draws were sequenced), so it is bounded only loosely.
  EXPECT_LT(position_error, (newest->T_w_b.p() - truth_newest.T_w_b.p()).norm() + 0.005);
  EXPECT_LT(velocity_error, (newest->v_w_b - truth_newest.v_w_b).norm() + 0.02);
  EXPECT_LT(rotation_error, so3::AngularDistance(newest->T_w_b.q(), truth_newest.T_w_b.q()) + 1e-3);
  EXPECT_LT(position_error, 0.05);
  EXPECT_LT(velocity_error, 0.1);
  EXPECT_LT(rotation_error, 0.03);
}

}  // namespace
}  // namespace vio
