// VioPipeline on feature-level simulated data (Huang et al.'s circle): frame release against the
// IMU, hand-over from the initializer to the estimator, accuracy while tracking, bad input, and
// bit-identical runs whatever the heap layout.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "vio/backend/pipeline.h"
#include "vio/core/so3.h"
#include "vio/eval/evaluate.h"
#include "vio/sim/simulator.h"
#include "vio/sim/tracked_frames.h"

namespace vio {
namespace {

constexpr double kTrueTd = 0.03;  // s: images exposed 30 ms after their stamps

/// `laps` laps of the circle, 20 s each.
sim::SimulatedSequence MakeSequence(int laps = 1) {
  sim::Scenario scenario = sim::HuangCircleScenario(kTrueTd, /*seed=*/7);
  scenario.trajectory.circle.laps = laps;
  scenario.trajectory.circle.duration_s = 20.0 * laps;
  // What the KLT frontend delivers on rendered images (FrontendOptions::max_features, ~0.3 px
  // error), not the paper's 500 features with 1 px.
  scenario.features.max_per_frame = 150;
  scenario.features.pixel_noise_sigma = 0.3;
  StatusOr<sim::SimulatedSequence> sequence = sim::SimulateFeatures(scenario);
  CHECK(sequence.ok()) << sequence.status().message();
  return std::move(sequence).value();
}

PipelineSensors TrueSensors(const sim::SimulatedSequence& seq) {
  PipelineSensors sensors;
  sensors.cameras = {seq.truth.cameras[0]};
  // No prior: the initializer's default modes ignore the extrinsic guess; td starts at 0.
  sensors.cameras[0].T_b_c = Pose();
  sensors.cameras[0].td = 0.0;
  sensors.imu_noise = seq.truth.imu.noise;
  return sensors;
}

PipelineOptions TestOptions() {
  PipelineOptions options;
  options.initializer.convergence.max_data_time_s = 12.0;
  // Bounded by iterations only, so that a loaded machine gives the same result.
  options.backend.estimator.max_solver_time_s = 0.0;
  return options;
}

/// What a run produced.
struct RunResult {
  std::vector<PipelineFrameOutput> outputs;
  PipelineStats stats;
  std::vector<Status> imu_status;
};

/// Edits of the input stream for the bad-input cases.
struct Faults {
  std::function<bool(const ImuSample&)> drop_imu = [](const ImuSample&) { return false; };
  std::function<bool(const ImuSample&)> nan_imu = [](const ImuSample&) { return false; };
  std::function<bool(const TrackedFrame&)> strip_features = [](const TrackedFrame&) { return false; };
};

/// Feeds camera 0 and the IMU in stamp order (as a driver delivers them) up to `end_s`.
RunResult RunPipeline(const sim::SimulatedSequence& seq, const std::vector<TrackedFrame>& frames, double end_s,
                      const Faults& faults = Faults(), const PipelineOptions& options = TestOptions()) {
  StatusOr<VioPipeline> pipeline = VioPipeline::Create(options, TrueSensors(seq));
  CHECK(pipeline.ok()) << pipeline.status().message();
  const std::vector<ImuSample> imu = seq.ImuSamples();
  RunResult run;
  size_t next_imu = 0;
  const auto feed_imu_until = [&](double t) {
    for (; next_imu < imu.size() && imu[next_imu].t <= t; ++next_imu) {
      ImuSample sample = imu[next_imu];
      if (faults.drop_imu(sample)) continue;
      if (faults.nan_imu(sample)) sample.gyro.x() = std::numeric_limits<double>::quiet_NaN();
      run.imu_status.push_back(pipeline->AddImu(sample));
    }
  };
  for (const TrackedFrame& original : frames) {
    if (original.t > end_s) break;
    feed_imu_until(original.t);
    TrackedFrame frame = original;
    if (faults.strip_features(frame)) frame.features.clear();
    EXPECT_TRUE(pipeline->AddTrackedFrame(frame).ok());
    for (PipelineFrameOutput& o : pipeline->TakeOutputs()) run.outputs.push_back(std::move(o));
  }
  // The IMU that covers the last frames, wherever td and the initializer's bound put them.
  feed_imu_until(end_s + TestOptions().initializer.gyro.max_abs_td_s + 0.1);
  pipeline->Flush();
  for (PipelineFrameOutput& o : pipeline->TakeOutputs()) run.outputs.push_back(std::move(o));
  run.stats = pipeline->stats();
  return run;
}

/// SE(3)-aligned ATE of `estimate`.
double AteRmse(const sim::SimulatedSequence& seq, const io::Trajectory& estimate) {
  io::Trajectory groundtruth;
  for (const io::GroundTruthRecord& g : seq.groundtruth) groundtruth.push_back({g.t_ns, Pose(g.q_w_b, g.p_w_b)});
  StatusOr<eval::EvaluationResult> result = eval::EvaluateTrajectory(groundtruth, estimate, eval::EvaluationOptions());
  if (!result.ok()) {
    ADD_FAILURE() << result.status().message();
    return std::numeric_limits<double>::infinity();
  }
  return result->ate.translation_m.rmse;
}

/// The tracked states (those with an estimate) of each stretch between resets.
std::vector<io::Trajectory> Segments(const sim::SimulatedSequence& seq, const RunResult& run) {
  std::vector<io::Trajectory> segments(1);
  for (const PipelineFrameOutput& o : run.outputs) {
    if (o.stage == PipelineStage::kReset) segments.emplace_back();
    if (o.estimate) segments.back().push_back({seq.ToNs(o.estimate->t_imu), o.estimate->T_w_b});
  }
  return segments;
}

/// SE(3)-aligned ATE of the tracked states after the last hand-over.
double AteRmse(const sim::SimulatedSequence& seq, const RunResult& run) {
  return AteRmse(seq, Segments(seq, run).back());
}

const PipelineFrameOutput* LastTracked(const RunResult& run) {
  for (auto it = run.outputs.rbegin(); it != run.outputs.rend(); ++it) {
    if (it->stage == PipelineStage::kTracking) return &*it;
  }
  return nullptr;
}

class PipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sequence_ = new sim::SimulatedSequence(MakeSequence());
    frames_ = new std::vector<TrackedFrame>(sim::ToTrackedFrames(*sequence_, 0, sim::PixelSource::kNoisy));
  }
  static void TearDownTestSuite() {
    delete clean_run_;
    delete frames_;
    delete sequence_;
  }
  /// The whole sequence without faults, run once for the tests that need it.
  static const RunResult& CleanRun() {
    if (clean_run_ == nullptr) clean_run_ = new RunResult(RunPipeline(*sequence_, *frames_, kEndS));
    return *clean_run_;
  }
  static constexpr double kEndS = 18.0;
  static sim::SimulatedSequence* sequence_;
  static std::vector<TrackedFrame>* frames_;
  static RunResult* clean_run_;
};

sim::SimulatedSequence* PipelineTest::sequence_ = nullptr;
std::vector<TrackedFrame>* PipelineTest::frames_ = nullptr;
RunResult* PipelineTest::clean_run_ = nullptr;

TEST_F(PipelineTest, RejectsBadSensorsAndOptions) {
  PipelineSensors sensors = TrueSensors(*sequence_);
  sensors.cameras[0].td = std::numeric_limits<double>::quiet_NaN();
  StatusOr<VioPipeline> bad_td = VioPipeline::Create(TestOptions(), sensors);
  ASSERT_FALSE(bad_td.ok());
  EXPECT_NE(bad_td.status().message().find("td"), std::string::npos) << bad_td.status().message();
  // No camera is an error that says so; a second camera is refused by the monocular sliding window.
  StatusOr<VioPipeline> no_camera = VioPipeline::Create(TestOptions(), PipelineSensors());
  ASSERT_FALSE(no_camera.ok());
  EXPECT_NE(no_camera.status().message().find("sensors.cameras is empty"), std::string::npos)
      << no_camera.status().message();
  PipelineSensors stereo = TrueSensors(*sequence_);
  stereo.cameras.push_back(stereo.cameras[0]);
  stereo.cameras[1].name = "cam1";
  StatusOr<VioPipeline> two_cameras = VioPipeline::Create(TestOptions(), stereo);
  ASSERT_FALSE(two_cameras.ok());
  EXPECT_EQ(two_cameras.status().code(), StatusCode::kInvalidArgument);
  for (const char* part : {"estimator window", "holds 2 cameras", "sliding-window estimator is monocular"}) {
    EXPECT_NE(two_cameras.status().message().find(part), std::string::npos) << two_cameras.status().message();
  }
  PipelineOptions options = TestOptions();
  options.frontend.max_features = -1;
  StatusOr<VioPipeline> bad_options = VioPipeline::Create(options, TrueSensors(*sequence_));
  ASSERT_FALSE(bad_options.ok());
  EXPECT_NE(bad_options.status().message().find("frontend"), std::string::npos) << bad_options.status().message();
}

TEST_F(PipelineTest, EstimatorChoiceMakesEitherBackend) {
  PipelineOptions options = TestOptions();
  options.estimator = EstimatorKind::kMsckf;
  EXPECT_TRUE(VioPipeline::Create(options, TrueSensors(*sequence_)).ok());
  // Its options are validated on the way in.
  options.msckf.max_clones = 0;
  StatusOr<VioPipeline> bad = VioPipeline::Create(options, TrueSensors(*sequence_));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("msckf.max_clones"), std::string::npos) << bad.status().message();
  options = TestOptions();
  options.estimator = EstimatorKind::kWindow;
  EXPECT_TRUE(VioPipeline::Create(options, TrueSensors(*sequence_)).ok());
}

TEST_F(PipelineTest, FrontendStepRunsAloneWithoutTouchingTheBackend) {
  StatusOr<VioPipeline> pipeline = VioPipeline::Create(TestOptions(), TrueSensors(*sequence_));
  ASSERT_TRUE(pipeline.ok()) << pipeline.status().message();
  EXPECT_FALSE(pipeline->TrackImage(0.0, cv::Mat(), std::nullopt).ok());
  const CameraCalibration& cam = sequence_->truth.cameras[0];
  cv::Mat image(cam.height, cam.width, CV_8UC1);
  cv::randu(image, 0, 255);  // texture everywhere: corners to track
  const StatusOr<TrackedFrame> frame = pipeline->TrackImage(0.05, image, std::nullopt);
  ASSERT_TRUE(frame.ok()) << frame.status().message();
  EXPECT_FALSE(frame->features.empty());
  EXPECT_TRUE(pipeline->TakeOutputs().empty());
  EXPECT_EQ(pipeline->stats().frames_received, 0);
  EXPECT_FALSE(pipeline->RotationPrior(0.1).has_value());  // no IMU, no extrinsic yet
}

TEST_F(PipelineTest, FramesWaitForTheImuAndOverflowIsReported) {
  StatusOr<VioPipeline> pipeline = VioPipeline::Create(TestOptions(), TrueSensors(*sequence_));
  ASSERT_TRUE(pipeline.ok()) << pipeline.status().message();
  const int extra = 5;
  for (int i = 0; i < VioPipeline::kMaxQueuedFrames + extra; ++i) {
    ASSERT_TRUE(pipeline->AddTrackedFrame((*frames_)[i]).ok());
  }
  // No IMU yet: only the frames beyond the bound come out, rejected, oldest first.
  std::vector<PipelineFrameOutput> outputs = pipeline->TakeOutputs();
  ASSERT_EQ(outputs.size(), static_cast<size_t>(extra));
  for (int i = 0; i < extra; ++i) {
    EXPECT_EQ(outputs[i].stage, PipelineStage::kRejected);
    EXPECT_DOUBLE_EQ(outputs[i].t_cam, (*frames_)[i].t);
  }
  EXPECT_EQ(pipeline->stats().frames_rejected, extra);
  // A frame not after the previous one is refused and changes nothing.
  EXPECT_FALSE(pipeline->AddTrackedFrame((*frames_)[0]).ok());
  EXPECT_EQ(pipeline->stats().frames_received, VioPipeline::kMaxQueuedFrames + extra);

  // IMU up to the first queued frame's stamp plus the initializer's |td| bound releases it.
  const double bound = TestOptions().initializer.gyro.max_abs_td_s;
  const double first_t = (*frames_)[extra].t;
  for (const ImuSample& s : sequence_->ImuSamples()) {
    ASSERT_TRUE(pipeline->AddImu(s).ok());
    if (s.t >= first_t + bound) break;
  }
  outputs = pipeline->TakeOutputs();
  ASSERT_FALSE(outputs.empty());
  EXPECT_DOUBLE_EQ(outputs.front().t_cam, first_t);
  EXPECT_EQ(outputs.front().stage, PipelineStage::kInitializing);
  EXPECT_EQ(outputs.size(), 1u) << "frames released before the IMU covers them";
}

TEST_F(PipelineTest, BadImageIsRejectedByTheFrontendAndReported) {
  StatusOr<VioPipeline> pipeline = VioPipeline::Create(TestOptions(), TrueSensors(*sequence_));
  ASSERT_TRUE(pipeline.ok()) << pipeline.status().message();
  const CameraCalibration& camera = sequence_->truth.cameras[0];
  ASSERT_TRUE(pipeline->AddImage(0.3, cv::Mat()).ok());  // empty
  ASSERT_TRUE(pipeline->AddImage(0.35, cv::Mat(camera.height / 2, camera.width, CV_8UC1, cv::Scalar(128))).ok());
  ASSERT_TRUE(pipeline->AddImage(0.4, cv::Mat(camera.height, camera.width, CV_8UC1, cv::Scalar(128))).ok());
  EXPECT_FALSE(pipeline->AddImage(std::numeric_limits<double>::quiet_NaN(), cv::Mat()).ok());
  for (const ImuSample& s : sequence_->ImuSamples()) {
    ASSERT_TRUE(pipeline->AddImu(s).ok());
    if (s.t > 1.0) break;
  }
  const std::vector<PipelineFrameOutput> outputs = pipeline->TakeOutputs();
  ASSERT_EQ(outputs.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(outputs[i].stage, PipelineStage::kRejected);
    EXPECT_NE(outputs[i].message.find("frontend"), std::string::npos) << outputs[i].message;
  }
  // A blank but valid image is tracked (no corners) and goes to the initializer.
  EXPECT_EQ(outputs[2].stage, PipelineStage::kInitializing) << outputs[2].message;
  EXPECT_EQ(outputs[2].num_features, 0);
  EXPECT_EQ(pipeline->stats().frames_rejected, 2);
}

TEST_F(PipelineTest, InitializesAndTracksWithBoundedErrors) {
  const RunResult& run = CleanRun();
  ASSERT_GE(run.stats.initializations, 1)
      << "last initializer message: " << (run.outputs.empty() ? "" : run.outputs.back().message);
  EXPECT_EQ(run.stats.resets, 0);
  const PipelineFrameOutput* last = LastTracked(run);
  ASSERT_NE(last, nullptr);
  const CameraCalibration& truth = sequence_->truth.cameras[0];
  const double ate = AteRmse(*sequence_, run);
  const double td_err_ms = std::abs(last->estimate->camera0().td - truth.td) * 1e3;
  const double rot_err_deg = so3::AngularDistance(last->estimate->camera0().T_b_c.q(), truth.T_b_c.q()) * 180.0 / M_PI;
  const double trans_err_m = (last->estimate->camera0().T_b_c.p() - truth.T_b_c.p()).norm();
  int tracked = 0;
  double handover_t = 0.0, initializer_ms = 0.0, estimator_ms = 0.0;
  for (const PipelineFrameOutput& o : run.outputs) {
    tracked += o.stage == PipelineStage::kTracking ? 1 : 0;
    if (o.estimate && handover_t == 0.0) handover_t = o.t_cam;
    initializer_ms += o.times.initializer_ms;
    estimator_ms += o.times.estimator_ms;
  }
  std::printf(
      "pipeline: hand-over at %.2f s, %d frames tracked, ATE %.4f m, td err %.3f ms, R_b_c err %.3f deg, "
      "p_b_c err %.4f m; initializer %.0f ms, estimator %.0f ms in all\n",
      handover_t, tracked, ate, td_err_ms, rot_err_deg, trans_err_m, initializer_ms, estimator_ms);
  EXPECT_GT(tracked, 150);
  EXPECT_LT(ate, 0.03);
  EXPECT_LT(td_err_ms, 1.0);
  EXPECT_LT(rot_err_deg, 0.3);
  EXPECT_LT(trans_err_m, 0.02);
  // Outputs come in frame order, one per frame.
  for (size_t i = 1; i < run.outputs.size(); ++i) EXPECT_LT(run.outputs[i - 1].t_cam, run.outputs[i].t_cam);
}

double HandoverTime(const RunResult& run) {
  for (const PipelineFrameOutput& o : run.outputs) {
    if (o.estimate) return o.t_cam;
  }
  return -1.0;
}

/// Checks the NaN samples were refused with a message and counted.
void ExpectNanImuRefused(const RunResult& run) {
  int refused = 0;
  for (const Status& s : run.imu_status) {
    if (s.ok()) continue;
    ++refused;
    EXPECT_NE(s.message().find("not finite"), std::string::npos) << s.message();
  }
  EXPECT_GT(refused, 0);
  EXPECT_EQ(run.stats.imu_rejected, refused);
}

std::vector<const PipelineFrameOutput*> FramesWithoutFeatures(const RunResult& run) {
  std::vector<const PipelineFrameOutput*> empty;
  for (const PipelineFrameOutput& o : run.outputs) {
    if (o.num_features == 0) empty.push_back(&o);
  }
  return empty;
}

Faults EmptyFrameAndNanImu(double empty_t, double nan_t) {
  Faults faults;
  faults.strip_features = [empty_t](const TrackedFrame& f) { return std::abs(f.t - empty_t) < 1e-3; };
  faults.nan_imu = [nan_t](const ImuSample& s) { return std::abs(s.t - nan_t) < 0.012; };
  return faults;
}

TEST_F(PipelineTest, BadInputWhileInitializingIsReported) {
  const RunResult run = RunPipeline(*sequence_, *frames_, 3.0, EmptyFrameAndNanImu(1.0, 1.5));
  EXPECT_EQ(run.outputs.size(), static_cast<size_t>(run.stats.frames_received));
  ExpectNanImuRefused(run);
  const std::vector<const PipelineFrameOutput*> empty = FramesWithoutFeatures(run);
  ASSERT_EQ(empty.size(), 1u);
  EXPECT_EQ(empty[0]->stage, PipelineStage::kInitializing) << empty[0]->message;
  EXPECT_EQ(run.stats.frames_rejected, 0);
}

// A frame without features, NaN samples, then an IMU gap longer than the estimator bridges.
TEST_F(PipelineTest, BadInputWhileTrackingIsReportedAndRecoveredFrom) {
  const double handover_t = HandoverTime(CleanRun());
  ASSERT_GT(handover_t, 0.0) << "the clean run never initialized";
  const double gap_begin = handover_t + 2.0, gap_end = gap_begin + 0.8;
  ASSERT_GT(gap_end - gap_begin, TestOptions().backend.estimator.max_bridged_imu_gap_s);
  Faults faults = EmptyFrameAndNanImu(handover_t + 1.0, handover_t + 1.5);
  faults.drop_imu = [&](const ImuSample& s) { return s.t > gap_begin && s.t < gap_end; };
  const RunResult run = RunPipeline(*sequence_, *frames_, gap_end + 1.0, faults);
  ASSERT_NEAR(HandoverTime(run), handover_t, 1e-9) << "faults before the hand-over changed it";

  EXPECT_EQ(run.outputs.size(), static_cast<size_t>(run.stats.frames_received));
  ExpectNanImuRefused(run);
  // The estimator takes the frame without features (it counts as a weak frame).
  const std::vector<const PipelineFrameOutput*> empty = FramesWithoutFeatures(run);
  ASSERT_EQ(empty.size(), 1u);
  EXPECT_EQ(empty[0]->stage, PipelineStage::kTracking) << empty[0]->message;
  // The gap: a reset naming it, then initialization again.
  const auto reset = std::find_if(run.outputs.begin(), run.outputs.end(),
                                  [](const PipelineFrameOutput& o) { return o.stage == PipelineStage::kReset; });
  ASSERT_NE(reset, run.outputs.end()) << "the IMU gap went unnoticed";
  EXPECT_EQ(reset->estimator_failure, EstimatorFailure::kImuGap) << reset->message;
  EXPECT_GE(reset->t_cam, gap_begin);
  EXPECT_LE(reset->t_cam, gap_end + 0.1);
  EXPECT_EQ(run.stats.resets, 1);
  EXPECT_EQ(run.stats.imu_gaps, 1);
  EXPECT_EQ(run.stats.imu_gaps_bridged, 0);
  EXPECT_NEAR(run.stats.longest_imu_gap_s, gap_end - gap_begin, 0.011);
  for (auto it = std::next(reset); it != run.outputs.end(); ++it) {
    EXPECT_EQ(it->stage, PipelineStage::kInitializing) << it->t_cam << " s: " << it->message;
  }
}

/// The stamps of the two samples around a gap of `length` (s; at most that, on the IMU's grid)
/// that starts at the last sample at or before t: drop the samples strictly between them.
std::pair<double, double> ImuGapAt(const sim::SimulatedSequence& seq, double t, double length) {
  double before = -1.0, after = -1.0;
  for (const ImuSample& s : seq.ImuSamples()) {
    if (s.t <= t) before = s.t;
    if (before >= 0.0 && s.t <= before + length + 1e-9) after = s.t;
  }
  return {before, after};
}

// Gaps of 305 ms and 500 ms while tracking: bridged (the IMU factor across each weak, vision
// carrying the state), no reset, and the accuracy of the clean run.
TEST_F(PipelineTest, ImuGapsUpToHalfASecondAreBridgedWithoutAReset) {
  const double handover_t = HandoverTime(CleanRun());
  ASSERT_GT(handover_t, 0.0) << "the clean run never initialized";
  const std::vector<std::pair<double, double>> gaps = {ImuGapAt(*sequence_, handover_t + 2.0, 0.305),
                                                       ImuGapAt(*sequence_, handover_t + 5.0, 0.5)};
  Faults faults;
  faults.drop_imu = [&](const ImuSample& s) {
    return std::any_of(gaps.begin(), gaps.end(), [&](const auto& g) { return s.t > g.first && s.t < g.second; });
  };
  const RunResult run = RunPipeline(*sequence_, *frames_, kEndS, faults);
  const double ate = AteRmse(*sequence_, run), clean_ate = AteRmse(*sequence_, CleanRun());
  std::printf(
      "IMU gaps of 305 and 500 ms: %d resets, %d of %d gaps bridged (longest %.3f s), ATE %.4f m (clean %.4f m)\n",
      run.stats.resets, run.stats.imu_gaps_bridged, run.stats.imu_gaps, run.stats.longest_imu_gap_s, ate, clean_ate);
  EXPECT_EQ(run.stats.resets, 0);
  EXPECT_EQ(run.stats.imu_gaps, 2);
  EXPECT_EQ(run.stats.imu_gaps_bridged, 2);
  EXPECT_NEAR(run.stats.longest_imu_gap_s, 0.5, 1e-6);
  EXPECT_LT(ate, 0.03);
  EXPECT_LT(ate, 2.0 * clean_ate + 0.005);
}

// Features lost for a second (a dark or blinded camera): the estimator fails (too few tracks),
// the pipeline re-initializes, and the new estimate continues the old world frame, so one SE(3)
// alignment of the whole run fits within the dead-reckoning error of the carried state. Without the continuation
// (the control) the whole-run figure is far worse, so the check can fail. Two laps, so that the
// second initialization has the time the first one needed.
TEST_F(PipelineTest, AfterAResetTheTrajectoryContinuesInThePreviousWorldFrame) {
  const sim::SimulatedSequence two_laps = MakeSequence(2);
  const std::vector<TrackedFrame> frames = sim::ToTrackedFrames(two_laps, 0, sim::PixelSource::kNoisy);
  const double handover_t = HandoverTime(CleanRun());
  ASSERT_GT(handover_t, 0.0) << "the clean run never initialized";
  const double dark_begin = handover_t + 2.0, dark_end = dark_begin + 1.0, end_s = 38.0;
  Faults faults;
  faults.strip_features = [&](const TrackedFrame& f) { return f.t >= dark_begin && f.t < dark_end; };
  PipelineOptions separate_frames = TestOptions();
  separate_frames.recovery.continue_world_frame = false;
  const RunResult run = RunPipeline(two_laps, frames, end_s, faults);
  const RunResult control = RunPipeline(two_laps, frames, end_s, faults, separate_frames);
  ASSERT_LT(HandoverTime(run), dark_begin) << "the dark second came before the first initialization";

  ASSERT_EQ(run.stats.resets, 1);
  ASSERT_EQ(run.stats.initializations, 2) << "no re-initialization before the end of the data";
  EXPECT_EQ(run.stats.world_frame_continuations, 1);
  EXPECT_EQ(control.stats.world_frame_continuations, 0);
  const std::vector<io::Trajectory> segments = Segments(two_laps, run);
  ASSERT_EQ(segments.size(), 2u);
  io::Trajectory whole = segments[0];
  whole.insert(whole.end(), segments[1].begin(), segments[1].end());
  io::Trajectory control_whole;
  for (const io::Trajectory& segment : Segments(two_laps, control)) {
    control_whole.insert(control_whole.end(), segment.begin(), segment.end());
  }
  const double first = AteRmse(two_laps, segments[0]), second = AteRmse(two_laps, segments[1]);
  const double whole_ate = AteRmse(two_laps, whole), control_ate = AteRmse(two_laps, control_whole);
  // The jump at the hand-over: the first new position against the truth, under the alignment of
  // the segment before the reset.
  io::Trajectory before_and_first = segments[0];
  before_and_first.push_back(segments[1].front());
  io::Trajectory groundtruth;
  for (const io::GroundTruthRecord& g : two_laps.groundtruth) groundtruth.push_back({g.t_ns, Pose(g.q_w_b, g.p_w_b)});
  const StatusOr<eval::EvaluationResult> old_frame =
      eval::EvaluateTrajectory(groundtruth, before_and_first, eval::EvaluationOptions());
  ASSERT_TRUE(old_frame.ok()) << old_frame.status().message();
  const auto truth = std::min_element(groundtruth.begin(), groundtruth.end(), [&](const auto& a, const auto& b) {
    return std::llabs(a.t_ns - segments[1].front().t_ns) < std::llabs(b.t_ns - segments[1].front().t_ns);
  });
  const double jump = (old_frame->aligned_estimate.back().T_w_b.p() - truth->T_w_b.p()).norm();
  std::printf(
      "dark second: ATE per segment %.4f / %.4f m, whole run %.4f m (separate world frames: %.4f m); first new "
      "position %.3f m off under the old segment's alignment, %.2f s after the last old one\n",
      first, second, whole_ate, control_ate, jump, (segments[1].front().t_ns - segments[0].back().t_ns) * 1e-9);
  // The carried state's dead reckoning (about 6 s here: from the last good state to the new
  // initializer's oldest keyframe) is what the whole-run figure adds to the segments' own.
  EXPECT_LT(whole_ate, 0.1);
  EXPECT_LT(jump, 0.25);
  EXPECT_GT(control_ate, 5.0 * whole_ate);
}

// Every estimate of a run, one line per frame, doubles in hex (exact): equal text is equal bits.
std::string TrajectoryText(const RunResult& run) {
  std::string text;
  char line[1024];
  for (const PipelineFrameOutput& o : run.outputs) {
    if (!o.estimate) continue;
    const EstimatorFrameOutput& e = *o.estimate;
    const Eigen::Quaterniond& q = e.T_w_b.q();
    const Eigen::Vector3d& p = e.T_w_b.p();
    const Eigen::Quaterniond& q_bc = e.camera0().T_b_c.q();
    const Eigen::Vector3d& p_bc = e.camera0().T_b_c.p();
    std::snprintf(
        line, sizeof(line),
        "%a %a | %a %a %a %a | %a %a %a | %a %a %a | %a %a %a | %a %a %a | %a %a %a %a | %a %a %a | %a | %d\n", e.t_cam,
        e.t_imu, q.w(), q.x(), q.y(), q.z(), p.x(), p.y(), p.z(), e.v_w_b.x(), e.v_w_b.y(), e.v_w_b.z(), e.bg.x(),
        e.bg.y(), e.bg.z(), e.ba.x(), e.ba.y(), e.ba.z(), q_bc.w(), q_bc.x(), q_bc.y(), q_bc.z(), p_bc.x(), p_bc.y(),
        p_bc.z(), e.camera0().td, static_cast<int>(o.stage));
    text += line;
  }
  return text;
}

/// Where the two texts first differ, for the failure message.
std::string FirstDifference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(sa, la));
    const bool more_b = static_cast<bool>(std::getline(sb, lb));
    if (!more_a && !more_b) return "equal";
    if (la != lb || more_a != more_b) {
      return "line " + std::to_string(line) + ":\n  " + (more_a ? la : "<end>") + "\n  " + (more_b ? lb : "<end>");
    }
  }
}

/// Blocks of the sizes the estimator allocates (landmark map nodes, states, observation vectors),
/// half of them freed in a shuffled order: the allocator then hands out addresses in an order
/// unrelated to a fresh heap's, so anything that orders by address sees another order.
class ScrambledHeap {
 public:
  explicit ScrambledHeap(unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<std::unique_ptr<char[]>> blocks;
    for (int i = 0; i < 20000; ++i) {
      blocks.emplace_back(new char[16 * (1 + rng() % 32)]);
      blocks.back()[0] = static_cast<char>(i);
    }
    std::shuffle(blocks.begin(), blocks.end(), rng);
    for (size_t i = 0; i < blocks.size(); ++i) {
      if (i % 2 == 0) kept_.push_back(std::move(blocks[i]));
    }
  }

 private:
  std::vector<std::unique_ptr<char[]>> kept_;
};

// Set in the child process of the test below: where the child writes its trajectory.
constexpr char kChildOutputVariable[] = "VIO_DETERMINISM_CHILD_OUT";

// The same input gives the same bits: twice in this process (the second run on a scrambled heap)
// and once in a child process (this test alone) with another malloc configuration.
TEST_F(PipelineTest, RunsAreBitIdenticalWhateverTheHeapLayout) {
  const std::string first = TrajectoryText(CleanRun());
  if (const char* child_output = std::getenv(kChildOutputVariable)) {
    std::ofstream(child_output) << first;
    return;
  }
  ASSERT_GT(std::count(first.begin(), first.end(), '\n'), 50) << "too few estimates to compare";

  std::string second;
  {
    const ScrambledHeap scrambled(/*seed=*/1);
    second = TrajectoryText(RunPipeline(*sequence_, *frames_, kEndS));
  }
  EXPECT_TRUE(first == second) << "second run in this process differs at " << FirstDifference(first, second);

  const std::string child_output = ::testing::TempDir() + "determinism_child_" + std::to_string(getpid()) + ".txt";
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  char self[4096] = {};
  ASSERT_GT(readlink("/proc/self/exe", self, sizeof(self) - 1), 0);
  const std::string command = std::string("env ") + kChildOutputVariable + "='" + child_output +
                              "' GLIBC_TUNABLES=glibc.malloc.mmap_threshold=4096 '" + self +
                              "' --gtest_filter=" + test->test_suite_name() + "." + test->name() + " > '" +
                              child_output + ".log' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command << " failed; its output is in " << child_output << ".log";
  std::ifstream in(child_output);
  const std::string third((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(first == third) << "the child process differs at " << FirstDifference(first, third);
  std::remove(child_output.c_str());
  std::remove((child_output + ".log").c_str());
}

}  // namespace
}  // namespace vio
