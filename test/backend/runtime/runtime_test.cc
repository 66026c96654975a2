// vio::Runtime on feature-level simulated data (Huang et al.'s circle): the same outputs as
// VioPipeline when nothing is dropped, concurrent pushes, the drop policy and its counters, stop
// while busy, two instances at once, the real-time mode. No wall-clock assertion: where the worker
// must be behind, a callback holds it.

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "delivered.h"
#include "vio/backend/runtime.h"
#include "vio/sim/simulator.h"
#include "vio/sim/tracked_frames.h"

namespace vio {
namespace {

constexpr double kTrueTd = 0.03;  // s
constexpr double kEndS = 11.5;    // s of data: initializes (at 9 s) and tracks 2.5 s

PipelineOptions TestOptions() {
  PipelineOptions options;
  options.initializer.convergence.max_data_time_s = 12.0;
  // Bounded by iterations only, so that a loaded machine gives the same result.
  options.backend.estimator.max_solver_time_s = 0.0;
  return options;
}

/// Queues that never drop on this data.
RuntimeOptions Unbounded() {
  RuntimeOptions options;
  options.max_queued_images = 100000;
  options.max_queued_imu = 1000000;
  return options;
}

/// One measurement of the push order a driver gives: IMU up to each frame, then the frame.
struct Measurement {
  std::optional<ImuSample> imu;
  std::optional<TrackedFrame> frame;
};

class RuntimeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim::Scenario scenario = sim::HuangCircleScenario(kTrueTd, /*seed=*/7);
    scenario.features.max_per_frame = 150;
    scenario.features.pixel_noise_sigma = 0.3;
    StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario);
    CHECK(seq.ok()) << seq.status().message();
    sequence_ = new sim::SimulatedSequence(std::move(seq).value());
    measurements_ = new std::vector<Measurement>(MakeMeasurements(*sequence_));
    reference_ = new Delivered(RunPipeline());
  }
  static void TearDownTestSuite() {
    delete reference_;
    delete measurements_;
    delete sequence_;
  }

  static std::vector<Measurement> MakeMeasurements(const sim::SimulatedSequence& seq) {
    const std::vector<ImuSample> imu = seq.ImuSamples();
    std::vector<Measurement> out;
    size_t next = 0;
    const auto imu_until = [&](double t) {
      for (; next < imu.size() && imu[next].t <= t; ++next) out.push_back({imu[next], std::nullopt});
    };
    for (const TrackedFrame& frame : sim::ToTrackedFrames(seq, 0, sim::PixelSource::kNoisy)) {
      if (frame.t > kEndS) break;
      imu_until(frame.t);
      out.push_back({std::nullopt, frame});
    }
    imu_until(kEndS + TestOptions().initializer.gyro.max_abs_td_s + 0.1);
    return out;
  }

  static PipelineSensors Sensors() {
    PipelineSensors sensors;
    sensors.cameras = {sequence_->truth.cameras[0]};
    sensors.cameras[0].T_b_c = Pose();
    sensors.cameras[0].td = 0.0;
    sensors.imu_noise = sequence_->truth.imu.noise;
    return sensors;
  }

  /// The synchronous reference: VioPipeline fed in the same order on this thread.
  static Delivered RunPipeline() {
    StatusOr<VioPipeline> pipeline = VioPipeline::Create(TestOptions(), Sensors());
    CHECK(pipeline.ok()) << pipeline.status().message();
    Delivered out;
    for (const Measurement& m : *measurements_) {
      if (m.imu) {
        CHECK(pipeline->AddImu(*m.imu).ok());
        const std::optional<PropagatedState>& p = pipeline->propagated();
        if (pipeline->tracking() && p && p->t_imu == m.imu->t) out.propagated.push_back(*p);
      } else {
        CHECK(pipeline->AddTrackedFrame(*m.frame).ok());
      }
      for (PipelineFrameOutput& o : pipeline->TakeOutputs()) out.frames.push_back(std::move(o));
    }
    pipeline->Flush();
    for (PipelineFrameOutput& o : pipeline->TakeOutputs()) out.frames.push_back(std::move(o));
    return out;
  }

  static std::unique_ptr<Runtime> MakeRuntime(const RuntimeOptions& options, Delivered* delivered,
                                              std::mutex* mutex = nullptr) {
    StatusOr<std::unique_ptr<Runtime>> runtime = Runtime::Create(TestOptions(), Sensors(), options);
    CHECK(runtime.ok()) << runtime.status().message();
    RuntimeCallbacks callbacks;
    callbacks.on_frame = [delivered, mutex](const PipelineFrameOutput& o) {
      std::unique_lock<std::mutex> lock;
      if (mutex != nullptr) lock = std::unique_lock<std::mutex>(*mutex);
      delivered->frames.push_back(o);
    };
    callbacks.on_propagated = [delivered, mutex](const PropagatedState& p) {
      std::unique_lock<std::mutex> lock;
      if (mutex != nullptr) lock = std::unique_lock<std::mutex>(*mutex);
      delivered->propagated.push_back(p);
    };
    CHECK((*runtime)->SetCallbacks(std::move(callbacks)).ok());
    return std::move(runtime).value();
  }

  /// Pushes every measurement in order from this thread.
  static void PushAll(Runtime* runtime) {
    for (const Measurement& m : *measurements_) {
      const Status s = m.imu ? runtime->PushImu(*m.imu) : runtime->PushTrackedFrame(*m.frame);
      ASSERT_TRUE(s.ok()) << s.message();
    }
  }

  static sim::SimulatedSequence* sequence_;
  static std::vector<Measurement>* measurements_;
  static Delivered* reference_;
};

sim::SimulatedSequence* RuntimeTest::sequence_ = nullptr;
std::vector<Measurement>* RuntimeTest::measurements_ = nullptr;
Delivered* RuntimeTest::reference_ = nullptr;

int TrackedCount(const Delivered& d) {
  int n = 0;
  for (const PipelineFrameOutput& o : d.frames) n += o.stage == PipelineStage::kTracking ? 1 : 0;
  return n;
}

TEST_F(RuntimeTest, ReferenceRunTracks) {
  // Otherwise the comparisons below would compare initializer outputs only.
  EXPECT_GT(TrackedCount(*reference_), 30);
  EXPECT_GT(reference_->propagated.size(), 300u);
}

TEST_F(RuntimeTest, SameOutputsAsThePipelineWhenNothingIsDropped) {
  Delivered delivered;
  std::unique_ptr<Runtime> runtime = MakeRuntime(Unbounded(), &delivered);
  ASSERT_TRUE(runtime->Start().ok());
  PushAll(runtime.get());
  runtime->Stop();
  ExpectIdentical(*reference_, delivered);

  const RuntimeHealth h = runtime->health();
  EXPECT_EQ(h.stage, RuntimeStage::kTracking);
  EXPECT_EQ(h.counters.frames_out, static_cast<int64_t>(reference_->frames.size()));
  EXPECT_EQ(h.counters.propagated_out, static_cast<int64_t>(reference_->propagated.size()));
  EXPECT_EQ(h.counters.images_dropped_queue_full + h.counters.images_dropped_realtime, 0);
  EXPECT_EQ(h.image_queue_depth + h.imu_queue_depth, 0);
  EXPECT_TRUE(h.seconds_since_good_estimate.has_value());
  EXPECT_FALSE(h.pose_covariance.has_value()) << "backend.estimator.pose_covariance is off by default";
  EXPECT_EQ(h.image_to_pose.count, TrackedCount(*reference_) + 1);  // the hand-over frame has an estimate too
  EXPECT_EQ(h.imu_to_propagated.count, h.counters.propagated_out);
  EXPECT_LE(h.image_to_pose.median_ms, h.image_to_pose.p99_ms);
  EXPECT_GT(h.worker_cpu_s, 0.0);
  EXPECT_EQ(runtime->pipeline_stats().frames_received, static_cast<int>(reference_->frames.size()));
}

TEST_F(RuntimeTest, ConcurrentPushesFromSeveralThreads) {
  // A camera thread and an IMU thread (each in its own stamp order), and a thread polling health.
  Delivered delivered;
  std::mutex mutex;
  std::unique_ptr<Runtime> runtime = MakeRuntime(Unbounded(), &delivered, &mutex);
  ASSERT_TRUE(runtime->Start().ok());
  std::atomic<bool> done{false};
  std::thread imu_thread([&] {
    for (const Measurement& m : *measurements_) {
      if (m.imu) {
        EXPECT_TRUE(runtime->PushImu(*m.imu).ok());
      }
    }
  });
  std::thread camera_thread([&] {
    for (const Measurement& m : *measurements_) {
      if (m.frame) {
        EXPECT_TRUE(runtime->PushTrackedFrame(*m.frame).ok());
      }
    }
  });
  std::thread poll_thread([&] {
    while (!done) {
      const RuntimeHealth h = runtime->health();
      EXPECT_GE(h.image_queue_depth, 0);
      std::this_thread::yield();
    }
  });
  imu_thread.join();
  camera_thread.join();
  runtime->Stop();
  done = true;
  poll_thread.join();

  const RuntimeHealth h = runtime->health();
  int frames = 0, imu = 0;
  for (const Measurement& m : *measurements_) (m.imu ? imu : frames) += 1;
  EXPECT_EQ(h.counters.imu_pushed, imu);
  EXPECT_EQ(h.counters.images_pushed, frames);
  EXPECT_EQ(h.counters.imu_refused_by_pipeline, 0);
  // Every frame gave one output, in order, whatever the interleaving (frames wait for their IMU).
  EXPECT_EQ(static_cast<int>(delivered.frames.size()), frames);
  for (size_t i = 1; i < delivered.frames.size(); ++i) {
    EXPECT_LT(delivered.frames[i - 1].t_cam, delivered.frames[i].t_cam);
  }
  for (size_t i = 1; i < delivered.propagated.size(); ++i) {
    EXPECT_LT(delivered.propagated[i - 1].t_imu, delivered.propagated[i].t_imu);
  }
}

TEST_F(RuntimeTest, QueueOverflowIsCountedAndImuIsNeverDroppedSilently) {
  RuntimeOptions options;
  options.max_queued_images = 3;
  options.max_queued_imu = 5;
  Delivered delivered;
  std::unique_ptr<Runtime> runtime = MakeRuntime(options, &delivered);
  // Not started: everything stays queued.
  std::vector<TrackedFrame> frames;
  std::vector<ImuSample> imu;
  for (const Measurement& m : *measurements_) {
    if (m.frame && frames.size() < 7) frames.push_back(*m.frame);
    if (m.imu && imu.size() < 8) imu.push_back(*m.imu);
  }
  for (const TrackedFrame& f : frames) EXPECT_TRUE(runtime->PushTrackedFrame(f).ok());
  int refused = 0;
  for (const ImuSample& s : imu) {
    const Status status = runtime->PushImu(s);
    if (!status.ok()) {
      ++refused;
      EXPECT_EQ(status.code(), StatusCode::kUnavailable);
      EXPECT_NE(status.message().find("IMU queue full"), std::string::npos) << status.message();
    }
  }
  RuntimeHealth h = runtime->health();
  EXPECT_EQ(refused, 3);
  EXPECT_EQ(h.counters.imu_refused_queue_full, 3);
  EXPECT_EQ(h.counters.imu_pushed, 5);
  EXPECT_EQ(h.counters.images_pushed, 7);
  EXPECT_EQ(h.counters.images_dropped_queue_full, 4);
  EXPECT_EQ(h.image_queue_depth, 3);
  EXPECT_EQ(h.imu_queue_depth, 5);
  // Stop processes what is queued (the newest 3 frames), on this thread since never started.
  runtime->Stop();
  h = runtime->health();
  EXPECT_EQ(h.counters.frames_out, 3);
  ASSERT_EQ(delivered.frames.size(), 3u);
  EXPECT_EQ(delivered.frames.front().t_cam, frames[4].t);
  EXPECT_EQ(runtime->PushImu(imu.back()).code(), StatusCode::kUnavailable);
  EXPECT_FALSE(runtime->Start().ok());
}

TEST_F(RuntimeTest, StopWhileBusyLosesNoOutput) {
  Delivered delivered;
  std::mutex mutex;
  std::unique_ptr<Runtime> runtime = MakeRuntime(Unbounded(), &delivered, &mutex);
  ASSERT_TRUE(runtime->Start().ok());
  // Stop from another thread while this one still pushes: each push is either taken (and its
  // output delivered) or refused.
  std::promise<void> half;
  std::thread stopper([&] {
    half.get_future().wait();
    runtime->Stop();
  });
  int accepted_frames = 0, refused = 0;
  for (size_t i = 0; i < measurements_->size(); ++i) {
    if (i == measurements_->size() / 2) half.set_value();
    const Measurement& m = (*measurements_)[i];
    const Status s = m.imu ? runtime->PushImu(*m.imu) : runtime->PushTrackedFrame(*m.frame);
    if (s.ok()) {
      accepted_frames += m.frame ? 1 : 0;
    } else {
      EXPECT_EQ(s.code(), StatusCode::kUnavailable);
      ++refused;
    }
  }
  stopper.join();
  const RuntimeHealth h = runtime->health();
  EXPECT_EQ(h.counters.images_pushed, accepted_frames);
  EXPECT_EQ(static_cast<int>(delivered.frames.size()), accepted_frames);
  EXPECT_EQ(h.image_queue_depth + h.imu_queue_depth, 0);
  std::printf("stop while busy: %d frames accepted, %d measurements refused after Stop()\n", accepted_frames, refused);
}

TEST_F(RuntimeTest, DestructorStopsAndDelivers) {
  Delivered delivered;
  {
    std::unique_ptr<Runtime> runtime = MakeRuntime(Unbounded(), &delivered);
    ASSERT_TRUE(runtime->Start().ok());
    PushAll(runtime.get());
  }
  ExpectIdentical(*reference_, delivered);
}

TEST_F(RuntimeTest, TwoInstancesAtOnceAreIndependent) {
  Delivered a, b;
  std::unique_ptr<Runtime> runtime_a = MakeRuntime(Unbounded(), &a);
  std::unique_ptr<Runtime> runtime_b = MakeRuntime(Unbounded(), &b);
  ASSERT_TRUE(runtime_a->Start().ok());
  ASSERT_TRUE(runtime_b->Start().ok());
  std::thread feed_a([&] { PushAll(runtime_a.get()); });
  std::thread feed_b([&] { PushAll(runtime_b.get()); });
  feed_a.join();
  feed_b.join();
  runtime_a->Stop();
  runtime_b->Stop();
  ExpectIdentical(*reference_, a);
  ExpectIdentical(*reference_, b);
}

TEST_F(RuntimeTest, RealtimeModeSkipsFramesWhenBehind) {
  // The first frame's callback holds the worker until three newer frames wait: the real-time mode
  // then skips the two older ones and processes the newest.
  RuntimeOptions options = Unbounded();
  options.realtime = true;
  StatusOr<std::unique_ptr<Runtime>> created = Runtime::Create(TestOptions(), Sensors(), options);
  ASSERT_TRUE(created.ok()) << created.status().message();
  Runtime& runtime = **created;
  std::mutex mutex;
  std::condition_variable cv;
  bool entered = false, released = false;
  std::vector<double> out_t;
  RuntimeCallbacks callbacks;
  callbacks.on_frame = [&](const PipelineFrameOutput& o) {
    std::unique_lock<std::mutex> lock(mutex);
    out_t.push_back(o.t_cam);
    entered = true;
    cv.notify_all();
    cv.wait(lock, [&] { return released; });
  };
  ASSERT_TRUE(runtime.SetCallbacks(std::move(callbacks)).ok());
  std::vector<TrackedFrame> frames;
  for (const Measurement& m : *measurements_) {
    if (m.frame && frames.size() < 4) frames.push_back(*m.frame);
  }
  // IMU well past the frames (the initializer's |td| bound), so that each frame is processed when taken.
  for (const Measurement& m : *measurements_) {
    if (m.imu && m.imu->t < frames.back().t + 1.0) {
      ASSERT_TRUE(runtime.PushImu(*m.imu).ok());
    }
  }
  ASSERT_TRUE(runtime.PushTrackedFrame(frames[0]).ok());
  ASSERT_TRUE(runtime.Start().ok());
  {
    std::unique_lock<std::mutex> lock(mutex);
    cv.wait(lock, [&] { return entered; });
  }
  for (size_t i = 1; i < frames.size(); ++i) ASSERT_TRUE(runtime.PushTrackedFrame(frames[i]).ok());
  {
    std::unique_lock<std::mutex> lock(mutex);
    released = true;
    cv.notify_all();
    // Stop() only once the newest frame is out: while stopping, nothing is skipped.
    cv.wait(lock, [&] { return out_t.size() == 2; });
  }
  runtime.Stop();
  const RuntimeHealth h = runtime.health();
  EXPECT_EQ(h.counters.images_dropped_realtime, 2);
  ASSERT_EQ(out_t.size(), 2u);
  EXPECT_EQ(out_t[0], frames[0].t);
  EXPECT_EQ(out_t[1], frames[3].t);
}

TEST_F(RuntimeTest, HealthCallbackFollowsTheStages) {
  std::vector<RuntimeStage> stages;
  StatusOr<std::unique_ptr<Runtime>> created = Runtime::Create(TestOptions(), Sensors(), Unbounded());
  ASSERT_TRUE(created.ok());
  RuntimeCallbacks callbacks;
  callbacks.on_health = [&](const RuntimeHealth& h) { stages.push_back(h.stage); };
  ASSERT_TRUE((*created)->SetCallbacks(std::move(callbacks)).ok());
  ASSERT_TRUE((*created)->Start().ok());
  EXPECT_FALSE((*created)->SetCallbacks(RuntimeCallbacks()).ok()) << "callbacks only before Start()";
  PushAll(created->get());
  (*created)->Stop();
  ASSERT_FALSE(stages.empty());
  EXPECT_EQ(stages.back(), RuntimeStage::kTracking);
}

TEST(RuntimeOptionsTest, RejectsEmptyQueues) {
  RuntimeOptions options;
  options.max_queued_images = 0;
  EXPECT_FALSE(options.Validate().ok());
  options = RuntimeOptions();
  options.max_queued_imu = 0;
  EXPECT_FALSE(options.Validate().ok());
  EXPECT_TRUE(RuntimeOptions().Validate().ok());
}

}  // namespace
}  // namespace vio
