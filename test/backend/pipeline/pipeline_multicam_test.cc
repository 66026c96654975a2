// VioPipeline with two asynchronous cameras and a test estimator that reads both: what the
// estimator receives (camera indices, order, ids, IMU coverage), the initializer on camera 0
// only, the queue's (stamp, camera) order and its refusals.

#include <algorithm>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "vio/backend/pipeline.h"
#include "vio/core/so3.h"
#include "vio/sim/simulator.h"
#include "vio/sim/tracked_frames.h"

namespace vio {
namespace {

constexpr double kTd0 = 0.03;          // s: camera 0's true time offset
constexpr double kTd1 = kTd0 + 0.005;  // camera 1: its own td, 5 ms later
constexpr double kPhase1 = 0.025;      // camera 1 exposes half a 20 Hz period after camera 0

/// What the pipeline gave the estimator.
struct Received {
  int camera = 0;
  double t = 0.0;
  double imu_latest = 0.0;  ///< newest IMU sample at the call
  std::vector<FeatureObservation> features;
};

/// An estimator that reads `max_cameras` cameras, keeps nothing but a log, and answers every
/// frame with one CameraEstimate per camera.
class RecordingEstimator final : public Estimator {
 public:
  RecordingEstimator(int max_cameras, std::vector<Received>* log, std::vector<TrackedFrame>* start_frames)
      : max_cameras_(max_cameras), log_(log), start_frames_(start_frames) {}

  Status Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& frames, const ImuBuffer&) override {
    *start_frames_ = frames;
    newest_ = estimate.keyframes.back().T_w_b;
    status_ = EstimatorStatus::kTracking;
    return Status::Ok();
  }
  StatusOr<EstimatorFrameOutput> AddFrame(const TrackedFrame& frame, const ImuBuffer& imu) override {
    if (imu.back().t < RequiredImuTime(frame.camera, frame.t)) return Status::Error("IMU", StatusCode::kUnavailable);
    log_->push_back({frame.camera, frame.t, imu.back().t, frame.features});
    EstimatorFrameOutput out;
    out.t_cam = frame.t;
    out.t_imu = frame.t + kTd0;
    out.T_w_b = newest_;
    for (int c = 0; c < max_cameras_; ++c) {
      CameraEstimate camera;
      camera.camera = c;
      camera.td = c == 0 ? kTd0 : kTd1;
      out.cameras.push_back(camera);
    }
    return out;
  }
  void Propagate(const ImuBuffer&) override {}
  EstimatorStatus status() const override { return status_; }
  EstimatorFailure failure() const override { return EstimatorFailure::kNone; }
  const std::string& failure_message() const override { return no_message_; }
  const std::optional<PropagatedState>& propagated() const override { return propagated_; }
  double RequiredImuTime(int camera, double t_cam) const override { return t_cam + (camera == 0 ? kTd0 : kTd1); }
  void Reset() override { status_ = EstimatorStatus::kNotStarted; }
  int max_cameras() const override { return max_cameras_; }

 private:
  int max_cameras_;
  std::vector<Received>* log_;
  std::vector<TrackedFrame>* start_frames_;
  Pose newest_;
  EstimatorStatus status_ = EstimatorStatus::kNotStarted;
  std::string no_message_;
  std::optional<PropagatedState> propagated_;
};

/// Huang et al.'s circle seen by camera 0 and by a second camera, rotated 10 deg about its
/// optical axis and 6 cm to the side, at a 25 ms phase and its own td.
sim::SimulatedSequence TwoCameraSequence() {
  sim::Scenario scenario = sim::HuangCircleScenario(kTd0, /*seed=*/11);
  scenario.features.max_per_frame = 150;
  scenario.features.pixel_noise_sigma = 0.3;
  sim::SimCamera second = scenario.cameras[0];
  second.calibration.name = "cam1";
  second.calibration.td = kTd1;
  second.phase_s = kPhase1;
  const Pose T_c0_c1(so3::ExpQuaternion(Eigen::Vector3d(0.0, 0.0, 10.0 * M_PI / 180.0)),
                     Eigen::Vector3d(0.06, 0.0, 0.0));
  second.calibration.T_b_c = scenario.cameras[0].calibration.T_b_c * T_c0_c1;
  scenario.cameras.push_back(second);
  StatusOr<sim::SimulatedSequence> sequence = sim::SimulateFeatures(scenario);
  CHECK(sequence.ok()) << sequence.status().message();
  return std::move(sequence).value();
}

PipelineSensors Sensors(const sim::SimulatedSequence& seq) {
  PipelineSensors sensors;
  sensors.cameras = seq.truth.cameras;
  sensors.cameras[0].T_b_c = Pose();  // no prior for the initializer
  sensors.cameras[0].td = 0.0;
  sensors.imu_noise = seq.truth.imu.noise;
  return sensors;
}

PipelineOptions Options() {
  PipelineOptions options;
  options.initializer.convergence.max_data_time_s = 12.0;
  return options;
}

/// Frame `f` of camera `camera` as a pipeline user hands it over: ids unique across two cameras.
TrackedFrame ForPipeline(TrackedFrame f, int camera) {
  f.camera = camera;
  for (FeatureObservation& o : f.features) {
    o.camera = camera;
    o.id = 2 * o.id + camera;
  }
  return f;
}

/// Both cameras' frames that `keep` accepts, for the pipeline, in stamp order.
template <typename Keep>
std::vector<TrackedFrame> BothCameras(const sim::SimulatedSequence& seq, Keep&& keep) {
  std::vector<TrackedFrame> frames;
  for (int camera : {0, 1}) {
    for (const TrackedFrame& f : sim::ToTrackedFrames(seq, camera, sim::PixelSource::kNoisy)) {
      TrackedFrame tagged = ForPipeline(f, camera);
      if (keep(tagged)) frames.push_back(std::move(tagged));
    }
  }
  std::stable_sort(frames.begin(), frames.end(),
                   [](const TrackedFrame& a, const TrackedFrame& b) { return a.t < b.t; });
  return frames;
}

TEST(PipelineMultiCamera, EstimatorGetsBothCamerasInStampOrderInitializerCameraZeroOnly) {
  const sim::SimulatedSequence seq = TwoCameraSequence();
  const std::vector<TrackedFrame> frames = BothCameras(seq, [](const TrackedFrame&) { return true; });
  std::vector<Received> log;
  std::vector<TrackedFrame> start_frames;
  StatusOr<VioPipeline> pipeline =
      VioPipeline::Create(Options(), Sensors(seq), std::make_unique<RecordingEstimator>(2, &log, &start_frames));
  ASSERT_TRUE(pipeline.ok()) << pipeline.status().message();

  const std::vector<ImuSample> imu = seq.ImuSamples();
  size_t next_imu = 0;
  std::vector<PipelineFrameOutput> outputs;
  constexpr double kEndS = 12.0;
  for (const TrackedFrame& frame : frames) {
    if (frame.t > kEndS) break;
    for (; next_imu < imu.size() && imu[next_imu].t <= frame.t; ++next_imu)
      ASSERT_TRUE(pipeline->AddImu(imu[next_imu]).ok());
    ASSERT_TRUE(pipeline->AddTrackedFrame(frame).ok());
    for (PipelineFrameOutput& o : pipeline->TakeOutputs()) outputs.push_back(std::move(o));
  }
  ASSERT_TRUE(pipeline->tracking()) << pipeline->init_result().message;

  // The hand-over holds camera-0 frames only; the initializer never saw camera 1.
  ASSERT_FALSE(start_frames.empty());
  for (const TrackedFrame& f : start_frames) EXPECT_EQ(f.camera, 0);
  for (const PipelineFrameOutput& o : outputs) {
    if (o.camera == 1 && o.stage == PipelineStage::kInitializing) {
      EXPECT_EQ(o.message, "waiting for the initializer (camera 0)");
    }
  }

  // After it: both cameras, in (stamp, camera) order, each once the IMU covered its own td.
  ASSERT_GT(log.size(), 40u);
  std::set<int> cameras;
  for (size_t i = 0; i < log.size(); ++i) {
    const Received& r = log[i];
    cameras.insert(r.camera);
    EXPECT_GE(r.imu_latest, r.t + (r.camera == 0 ? kTd0 : kTd1)) << i;
    if (i > 0) {
      EXPECT_LT(std::make_pair(log[i - 1].t, log[i - 1].camera), std::make_pair(r.t, r.camera)) << i;
    }
    for (const FeatureObservation& f : r.features) {
      EXPECT_EQ(f.camera, r.camera);
      EXPECT_EQ(f.id % 2, r.camera);
    }
  }
  EXPECT_EQ(cameras, (std::set<int>{0, 1}));
  // Camera 1 alternates with camera 0 at its 25 ms phase.
  for (size_t i = 1; i < log.size(); ++i) {
    if (log[i].camera != log[i - 1].camera) {
      EXPECT_NEAR(log[i].t - log[i - 1].t, kPhase1, 1e-6) << i;
    }
  }
  // Every tracked output carries both cameras' calibration.
  for (const PipelineFrameOutput& o : outputs) {
    if (o.stage == PipelineStage::kTracking) {
      ASSERT_EQ(o.estimate->cameras.size(), 2u);
    }
  }
}

TEST(PipelineMultiCamera, QueueOrdersByStampAcrossCamerasAndRefusesLateFrames) {
  const sim::SimulatedSequence seq = TwoCameraSequence();
  std::vector<Received> log;
  std::vector<TrackedFrame> start_frames;
  StatusOr<VioPipeline> pipeline =
      VioPipeline::Create(Options(), Sensors(seq), std::make_unique<RecordingEstimator>(2, &log, &start_frames));
  ASSERT_TRUE(pipeline.ok()) << pipeline.status().message();
  TrackedFrame late;
  late.camera = 1;
  late.t = 0.975;
  TrackedFrame early;
  early.t = 1.0;
  // Camera 1's frame arrives after camera 0's later one; no IMU yet, so both wait.
  ASSERT_TRUE(pipeline->AddTrackedFrame(early).ok());
  ASSERT_TRUE(pipeline->AddTrackedFrame(late).ok());
  TrackedFrame repeated = early;
  const Status not_increasing = pipeline->AddTrackedFrame(repeated);
  EXPECT_FALSE(not_increasing.ok());
  EXPECT_NE(not_increasing.message().find("frame of cam0 at t = 1.000000 s: not after the previous frame"),
            std::string::npos)
      << not_increasing.message();
  pipeline->Flush();
  const std::vector<PipelineFrameOutput> outputs = pipeline->TakeOutputs();
  ASSERT_EQ(outputs.size(), 2u);
  EXPECT_EQ(outputs[0].camera, 1);
  EXPECT_EQ(outputs[0].t_cam, 0.975);
  EXPECT_EQ(outputs[1].camera, 0);
  // Now that t = 1.0 is processed, an earlier frame of camera 1 is refused.
  TrackedFrame too_late;
  too_late.camera = 1;
  too_late.t = 0.99;
  const Status refused = pipeline->AddTrackedFrame(too_late);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("arrived after a later frame"), std::string::npos) << refused.message();
  // A camera the sensors do not have, and a feature naming another camera.
  TrackedFrame unknown;
  unknown.camera = 2;
  unknown.t = 2.0;
  EXPECT_FALSE(pipeline->AddTrackedFrame(unknown).ok());
  TrackedFrame mislabelled;
  mislabelled.camera = 1;
  mislabelled.t = 2.0;
  mislabelled.features.emplace_back();  // camera 0 by default
  const Status wrong_camera = pipeline->AddTrackedFrame(mislabelled);
  EXPECT_FALSE(wrong_camera.ok());
  EXPECT_NE(wrong_camera.message().find("names camera 0"), std::string::npos) << wrong_camera.message();
}

TEST(PipelineMultiCamera, EstimatorReadingFewerCamerasIsRefused) {
  const sim::SimulatedSequence seq = TwoCameraSequence();
  std::vector<Received> log;
  std::vector<TrackedFrame> start_frames;
  StatusOr<VioPipeline> pipeline =
      VioPipeline::Create(Options(), Sensors(seq), std::make_unique<RecordingEstimator>(1, &log, &start_frames));
  ASSERT_FALSE(pipeline.ok());
  EXPECT_NE(pipeline.status().message().find("reads 1 camera(s); sensors.cameras holds 2"), std::string::npos)
      << pipeline.status().message();
}

TEST(PipelineMultiCamera, CameraThatFallsSilentOrGoesBackwardsIsReportedPerCamera) {
  const sim::SimulatedSequence seq = TwoCameraSequence();
  // Camera 1 stops sending from 3 s to 5 s and after 8 s.
  const std::vector<TrackedFrame> frames =
      BothCameras(seq, [](const TrackedFrame& f) { return f.camera == 0 || !((f.t > 3.0 && f.t < 5.0) || f.t > 8.0); });
  std::vector<Received> log;
  std::vector<TrackedFrame> start_frames;
  StatusOr<VioPipeline> pipeline =
      VioPipeline::Create(Options(), Sensors(seq), std::make_unique<RecordingEstimator>(2, &log, &start_frames));
  ASSERT_TRUE(pipeline.ok()) << pipeline.status().message();
  const std::vector<ImuSample> imu = seq.ImuSamples();
  size_t next_imu = 0;
  constexpr double kEndS = 10.0;
  bool sent_backwards = false;
  for (const TrackedFrame& frame : frames) {
    if (frame.t > kEndS) break;
    for (; next_imu < imu.size() && imu[next_imu].t <= frame.t; ++next_imu)
      ASSERT_TRUE(pipeline->AddImu(imu[next_imu]).ok());
    ASSERT_TRUE(pipeline->AddTrackedFrame(frame).ok());
    if (frame.camera == 1 && frame.t > 6.0 && !sent_backwards) {
      // One camera-1 frame stamped before its previous one.
      TrackedFrame backwards = frame;
      backwards.t -= 0.2;
      EXPECT_FALSE(pipeline->AddTrackedFrame(backwards).ok());
      sent_backwards = true;
    }
  }
  const PipelineStats& stats = pipeline->stats();
  ASSERT_EQ(stats.cameras.size(), 2u);
  const CameraStats& cam0 = stats.cameras[0];
  const CameraStats& cam1 = stats.cameras[1];
  EXPECT_EQ(cam0.silences, 0);
  EXPECT_FALSE(cam0.silent);
  EXPECT_EQ(cam0.frames_out_of_order, 0);
  EXPECT_LT(cam0.longest_silence_s, 0.06);
  // Silent from 3 s to 5 s, then again from 8 s to the end (10 s).
  EXPECT_EQ(cam1.silences, 2);
  EXPECT_TRUE(cam1.silent);
  EXPECT_EQ(cam1.frames_out_of_order, 1);
  EXPECT_NEAR(cam1.longest_silence_s, 2.05, 0.06);
  EXPECT_EQ(cam0.frames_received + cam1.frames_received, stats.frames_received);
}

}  // namespace
}  // namespace vio
