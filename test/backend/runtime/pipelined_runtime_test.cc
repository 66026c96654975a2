// Two-stage pipelining (StagingOptions::frontend_prediction_lag 1 and 3, RuntimeOptions::pipeline_threads
// 2) on rendered images of Huang et al.'s circle: the frontend thread's run gives the outputs of
// VioPipeline with its own stage fed in push order, bit for bit, through initialization, tracking
// and an estimator reset; Stop() drains what is queued; the options that cannot work are refused.
// No wall-clock assertion: where the worker must be behind, a callback holds it.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "delivered.h"
#include "vio/backend/runtime.h"
#include "vio/sim/simulator.h"

namespace vio {
namespace {

constexpr double kTrueTd = 0.03;  // s
constexpr double kEndS = 12.0;    // s of data: initializes (about 9 s) and tracks
/// IMU left out over [kGapStartS, kGapStartS + kGapS): longer than the estimator bridges.
constexpr double kGapStartS = 10.5;
constexpr double kGapS = 0.6;

PipelineOptions LagOptions() {
  PipelineOptions options;
  options.initializer.convergence.max_data_time_s = 12.0;
  // Bounded by iterations only, so that a loaded machine gives the same result.
  options.backend.estimator.max_solver_time_s = 0.0;
  options.staging.frontend_prediction_lag = 1;
  return options;
}

RuntimeOptions TwoThreads() {
  RuntimeOptions options;
  options.pipeline_threads = 2;
  options.max_queued_images = 100000;  // nothing dropped
  options.max_queued_imu = 1000000;
  return options;
}

/// One measurement in the order a driver pushes them: IMU up to each image, then the image.
struct Measurement {
  std::optional<ImuSample> imu;
  double t_cam = 0.0;
  cv::Mat image;
};

class PipelinedRuntimeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim::Scenario scenario = sim::HuangCircleScenario(kTrueTd, /*seed=*/7);
    StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario);
    CHECK(seq.ok()) << seq.status().message();
    sequence_ = new sim::SimulatedSequence(std::move(seq).value());
    StatusOr<sim::FrameRenderer> renderer = sim::FrameRenderer::Create(*sequence_, scenario.render);
    CHECK(renderer.ok()) << renderer.status().message();
    const std::vector<ImuSample> imu = sequence_->ImuSamples();
    measurements_ = new std::vector<Measurement>;
    size_t next = 0;
    const auto imu_until = [&](double t) {
      for (; next < imu.size() && imu[next].t <= t; ++next) measurements_->push_back({imu[next], 0.0, cv::Mat()});
    };
    for (const sim::FeatureFrame* frame : sequence_->CameraFrames(0)) {
      const double t = sequence_->ToSeconds(frame->t_ns);
      if (t > kEndS) break;
      imu_until(t);
      Measurement m;
      m.t_cam = t;
      renderer->Render(*frame, &m.image);
      measurements_->push_back(std::move(m));
    }
    imu_until(kEndS + LagOptions().initializer.gyro.max_abs_td_s + 0.1);
    reference_ = new Delivered(RunPipeline(LagOptions(), /*with_gap=*/false));
  }
  static void TearDownTestSuite() {
    delete reference_;
    delete measurements_;
    delete sequence_;
  }

  static PipelineSensors Sensors() {
    PipelineSensors sensors;
    sensors.cameras = {sequence_->truth.cameras[0]};
    sensors.cameras[0].T_b_c = Pose();
    sensors.cameras[0].td = 0.0;
    sensors.imu_noise = sequence_->truth.imu.noise;
    return sensors;
  }

  static bool InGap(const Measurement& m, bool with_gap) {
    return with_gap && m.imu && m.imu->t >= kGapStartS && m.imu->t < kGapStartS + kGapS;
  }

  /// The one-thread reference: VioPipeline with its own stage, fed in push order on this thread.
  static Delivered RunPipeline(const PipelineOptions& options, bool with_gap) {
    StatusOr<VioPipeline> pipeline = VioPipeline::Create(options, Sensors());
    CHECK(pipeline.ok()) << pipeline.status().message();
    Delivered out;
    for (const Measurement& m : *measurements_) {
      if (InGap(m, with_gap)) continue;
      if (m.imu) {
        CHECK(pipeline->AddImu(*m.imu).ok());
        const std::optional<PropagatedState>& p = pipeline->propagated();
        if (pipeline->tracking() && p && p->t_imu == m.imu->t) out.propagated.push_back(*p);
      } else {
        CHECK(pipeline->AddImage(m.t_cam, m.image).ok());
      }
      for (PipelineFrameOutput& o : pipeline->TakeOutputs()) out.frames.push_back(std::move(o));
    }
    pipeline->Flush();
    for (PipelineFrameOutput& o : pipeline->TakeOutputs()) out.frames.push_back(std::move(o));
    return out;
  }

  static std::unique_ptr<Runtime> MakeRuntime(const RuntimeOptions& options, Delivered* delivered,
                                              const std::function<void()>& on_frame_hook = nullptr,
                                              const PipelineOptions& pipeline_options = LagOptions()) {
    StatusOr<std::unique_ptr<Runtime>> runtime = Runtime::Create(pipeline_options, Sensors(), options);
    CHECK(runtime.ok()) << runtime.status().message();
    RuntimeCallbacks callbacks;
    // Callbacks run on the worker only: no lock needed until Stop() has joined it.
    callbacks.on_frame = [delivered, on_frame_hook](const PipelineFrameOutput& o) {
      if (on_frame_hook) on_frame_hook();
      delivered->frames.push_back(o);
    };
    callbacks.on_propagated = [delivered](const PropagatedState& p) { delivered->propagated.push_back(p); };
    CHECK((*runtime)->SetCallbacks(std::move(callbacks)).ok());
    return std::move(runtime).value();
  }

  static void PushAll(Runtime* runtime, bool with_gap) {
    for (const Measurement& m : *measurements_) {
      if (InGap(m, with_gap)) continue;
      const Status s = m.imu ? runtime->PushImu(*m.imu) : runtime->PushImage(m.t_cam, m.image);
      ASSERT_TRUE(s.ok()) << s.message();
    }
  }

  /// A runtime with `options` started, given every measurement (the IMU gap left out when
  /// `with_gap`) and stopped: its outputs are all in `delivered`.
  static std::unique_ptr<Runtime> RunToEnd(const RuntimeOptions& options, bool with_gap, Delivered* delivered,
                                           const PipelineOptions& pipeline_options = LagOptions()) {
    std::unique_ptr<Runtime> runtime = MakeRuntime(options, delivered, nullptr, pipeline_options);
    CHECK(runtime->Start().ok());
    PushAll(runtime.get(), with_gap);
    runtime->Stop();
    return runtime;
  }

  static sim::SimulatedSequence* sequence_;
  static std::vector<Measurement>* measurements_;
  /// RunPipeline(LagOptions(), no gap).
  static Delivered* reference_;
};

sim::SimulatedSequence* PipelinedRuntimeTest::sequence_ = nullptr;
std::vector<Measurement>* PipelinedRuntimeTest::measurements_ = nullptr;
Delivered* PipelinedRuntimeTest::reference_ = nullptr;

int Count(const Delivered& d, PipelineStage stage) {
  int n = 0;
  for (const PipelineFrameOutput& o : d.frames) n += o.stage == stage ? 1 : 0;
  return n;
}

/// Frames at which both runs have an estimate and the positions differ (the runs must have as
/// many frames: a failure otherwise).
int FramesWithOtherPositions(const Delivered& a, const Delivered& b) {
  EXPECT_EQ(a.frames.size(), b.frames.size());
  int differ = 0;
  for (size_t i = 0; i < std::min(a.frames.size(), b.frames.size()); ++i) {
    const std::optional<EstimatorFrameOutput>& ea = a.frames[i].estimate;
    const std::optional<EstimatorFrameOutput>& eb = b.frames[i].estimate;
    if (ea && eb && ea->T_w_b.p() != eb->T_w_b.p()) ++differ;
  }
  return differ;
}

TEST_F(PipelinedRuntimeTest, TwoThreadsGiveTheOneThreadOutputsBitForBit) {
  const Delivered& reference = *reference_;
  // Otherwise the comparison would compare initializer outputs only.
  ASSERT_GT(Count(reference, PipelineStage::kTracking), 30);
  EXPECT_EQ(Count(reference, PipelineStage::kRejected), 0);

  Delivered delivered;
  const std::unique_ptr<Runtime> runtime = RunToEnd(TwoThreads(), false, &delivered);
  ExpectIdentical(reference, delivered);

  const RuntimeHealth h = runtime->health();
  EXPECT_EQ(h.counters.frames_out, static_cast<int64_t>(reference.frames.size()));
  EXPECT_EQ(h.counters.images_dropped_queue_full + h.counters.images_dropped_realtime, 0);
  EXPECT_EQ(runtime->queued_images(), 0);
  EXPECT_GT(h.worker_cpu_s, 0.0);
  // The frontend ran on its own thread, its time reported with each frame.
  double frontend_ms = 0.0;
  for (const PipelineFrameOutput& o : delivered.frames) frontend_ms += o.times.frontend_ms;
  EXPECT_GT(frontend_ms, 0.0);
}

TEST_F(PipelinedRuntimeTest, TheLagChangesThePriorsAndSoTheOutputs) {
  // The bit-for-bit comparisons above would hold trivially if the lag changed nothing.
  PipelineOptions lag0 = LagOptions();
  lag0.staging.frontend_prediction_lag = 0;
  EXPECT_GT(FramesWithOtherPositions(RunPipeline(lag0, false), *reference_), 0);
}

TEST_F(PipelinedRuntimeTest, ADeeperLagGivesTheSameOutputsInBothRunnersThroughAReset) {
  // Lag 3: the frontend thread may run three frames ahead of the worker; the worker is held at
  // each output for a while so that it does, and the outputs must still be the one-thread ones.
  PipelineOptions lag3 = LagOptions();
  lag3.staging.frontend_prediction_lag = 3;
  const Delivered reference = RunPipeline(lag3, /*with_gap=*/true);
  ASSERT_GE(Count(reference, PipelineStage::kReset), 1);
  ASSERT_GT(Count(reference, PipelineStage::kTracking), 10);

  Delivered delivered;
  std::unique_ptr<Runtime> runtime = MakeRuntime(
      TwoThreads(), &delivered, [] { std::this_thread::sleep_for(std::chrono::milliseconds(2)); }, lag3);
  ASSERT_TRUE(runtime->Start().ok());
  PushAll(runtime.get(), /*with_gap=*/true);
  runtime->Stop();
  ExpectIdentical(reference, delivered);

  // Lag 3 reads other priors than lag 1, so the identity above is lag 3's own.
  EXPECT_GT(FramesWithOtherPositions(RunPipeline(LagOptions(), /*with_gap=*/true), reference), 0);
}

TEST_F(PipelinedRuntimeTest, OneThreadRuntimeWithTheLagIsThePipelineWithItsOwnStage) {
  const Delivered& reference = *reference_;
  RuntimeOptions one = TwoThreads();
  one.pipeline_threads = 1;
  Delivered delivered;
  const std::unique_ptr<Runtime> runtime = RunToEnd(one, false, &delivered);
  ExpectIdentical(reference, delivered);
}

TEST_F(PipelinedRuntimeTest, AResetGivesTheSameOutputsInBothRunners) {
  // The IMU gap fails the estimator: the frame after the failed one was tracked (on the frontend
  // thread) with the prior of the estimate before the failure, in both runners alike.
  const Delivered reference = RunPipeline(LagOptions(), /*with_gap=*/true);
  ASSERT_GE(Count(reference, PipelineStage::kReset), 1);
  ASSERT_GT(Count(reference, PipelineStage::kTracking), 10);

  Delivered delivered;
  const std::unique_ptr<Runtime> runtime = RunToEnd(TwoThreads(), true, &delivered);
  ExpectIdentical(reference, delivered);
  EXPECT_EQ(runtime->health().counters.resets, Count(reference, PipelineStage::kReset));
}

TEST_F(PipelinedRuntimeTest, StopDrainsWhatIsQueued) {
  const Delivered& reference = *reference_;
  // The worker is held at its first output until everything is pushed: Stop() then finds the
  // queues full, and must still deliver every frame with the same outputs.
  std::mutex mutex;
  std::condition_variable cv;
  bool pushed = false;
  Delivered delivered;
  std::unique_ptr<Runtime> runtime = MakeRuntime(TwoThreads(), &delivered, [&] {
    std::unique_lock<std::mutex> lock(mutex);
    cv.wait(lock, [&] { return pushed; });
  });
  ASSERT_TRUE(runtime->Start().ok());
  PushAll(runtime.get(), false);
  {
    std::lock_guard<std::mutex> lock(mutex);
    pushed = true;
  }
  cv.notify_all();
  runtime->Stop();
  ExpectIdentical(reference, delivered);
  EXPECT_FALSE(runtime->PushImu(measurements_->back().imu.value()).ok()) << "stopped: pushes are refused";
}

TEST_F(PipelinedRuntimeTest, AProducerWaitingForRoomIsNotHeldByFramesWaitingForImu) {
  // A replay as fast as the runtime goes (vio_run's): images only while the worker is behind on
  // fewer than the bound. Frames waiting in the stage for their IMU (pushed after them) do not
  // count, else the producer would wait for the IMU it holds. Nothing is dropped: the same outputs.
  RuntimeOptions bounded = TwoThreads();
  bounded.max_queued_images = 1;
  Delivered delivered;
  std::unique_ptr<Runtime> runtime = MakeRuntime(bounded, &delivered);
  ASSERT_TRUE(runtime->Start().ok());
  for (const Measurement& m : *measurements_) {
    if (!m.imu) {
      while (runtime->queued_images() >= bounded.max_queued_images) std::this_thread::yield();
    }
    const Status s = m.imu ? runtime->PushImu(*m.imu) : runtime->PushImage(m.t_cam, m.image);
    ASSERT_TRUE(s.ok()) << s.message();
  }
  runtime->Stop();
  EXPECT_EQ(runtime->health().counters.images_dropped_queue_full, 0);
  ExpectIdentical(*reference_, delivered);
}

TEST_F(PipelinedRuntimeTest, AFullQueueRefusesTheNewFrame) {
  // The placeholders carry the stage's ordinals, so none is dropped: the new frame is refused.
  RuntimeOptions bounded = TwoThreads();
  bounded.max_queued_images = 2;
  Delivered delivered;
  std::unique_ptr<Runtime> runtime = MakeRuntime(bounded, &delivered);  // not started: nothing drains
  int images = 0;
  for (const Measurement& m : *measurements_) {
    if (m.imu) continue;
    const Status s = runtime->PushImage(m.t_cam, m.image);
    EXPECT_EQ(s.ok(), images < 2) << images;
    if (!s.ok()) {
      EXPECT_EQ(s.code(), StatusCode::kUnavailable);
    }
    if (++images == 4) break;
  }
  EXPECT_EQ(runtime->queued_images(), 2);
  EXPECT_EQ(runtime->health().counters.images_dropped_queue_full, 2);
  runtime->Stop();
  EXPECT_EQ(delivered.frames.size(), 2u) << "both accepted frames are processed at Stop()";
}

TEST_F(PipelinedRuntimeTest, StopWithoutStartDrainsOnTheCallersThread) {
  const Delivered& reference = *reference_;
  Delivered delivered;
  std::unique_ptr<Runtime> runtime = MakeRuntime(TwoThreads(), &delivered);
  PushAll(runtime.get(), false);
  runtime->Stop();
  ExpectIdentical(reference, delivered);
}

TEST(PipelinedRuntimeOptions, TwoThreadsNeedTheLagAndOneCamera) {
  PipelineSensors sensors;
  CameraCalibration camera;
  camera.model = CameraModelType::kPinholeRadtan;
  camera.width = 640;
  camera.height = 480;
  camera.params = (Eigen::VectorXd(8) << 400, 400, 320, 240, 0, 0, 0, 0).finished();
  sensors.cameras = {camera};
  RuntimeOptions two;
  two.pipeline_threads = 2;
  PipelineOptions lag0;
  StatusOr<std::unique_ptr<Runtime>> refused = Runtime::Create(lag0, sensors, two);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("frontend_prediction_lag >= 1"), std::string::npos)
      << refused.status().message();
  PipelineOptions lag1 = lag0;
  lag1.staging.frontend_prediction_lag = 1;
  EXPECT_TRUE(Runtime::Create(lag1, sensors, two).ok());
  two.pipeline_threads = 3;
  EXPECT_FALSE(Runtime::Create(lag1, sensors, two).ok());
  lag1.staging.frontend_prediction_lag = kMaxFrontendPredictionLag;
  EXPECT_TRUE(Runtime::Create(lag1, sensors, RuntimeOptions{}).ok());
  lag1.staging.frontend_prediction_lag = kMaxFrontendPredictionLag + 1;
  EXPECT_FALSE(VioPipeline::Create(lag1, sensors).ok());
  // The stage's ordinals are the processing order with one camera only.
  lag1.staging.frontend_prediction_lag = 1;
  sensors.cameras.push_back(camera);
  sensors.cameras[1].name = "cam1";
  const StatusOr<VioPipeline> two_cameras = VioPipeline::Create(lag1, sensors);
  ASSERT_FALSE(two_cameras.ok());
  EXPECT_NE(two_cameras.status().message().find("one camera"), std::string::npos) << two_cameras.status().message();
}

}  // namespace
}  // namespace vio
