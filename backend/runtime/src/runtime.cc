#include "vio/backend/runtime.h"

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "vio/core/stats.h"

namespace vio {
namespace {

using Clock = std::chrono::steady_clock;

/// Two stamps closer than this are the same frame (s), as in the pipeline.
constexpr double kSameStampTolerance = 1e-6;

double MsBetween(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

/// Processor time of the calling thread (s), POSIX.
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// The newest `capacity` latency samples and the count of all.
class LatencyWindow {
 public:
  explicit LatencyWindow(int capacity) : capacity_(static_cast<size_t>(capacity)) { values_.reserve(capacity_); }

  void Add(double ms) {
    if (values_.size() < capacity_) {
      values_.push_back(ms);
    } else {
      values_[next_] = ms;
      next_ = (next_ + 1) % capacity_;
    }
    ++count_;
  }

  LatencySummary Summary() const {
    LatencySummary s;
    s.count = count_;
    if (!values_.empty()) {
      s.median_ms = Percentile(values_, 0.5);
      s.p99_ms = Percentile(values_, 0.99);
    }
    return s;
  }

 private:
  size_t capacity_;
  std::vector<double> values_;
  size_t next_ = 0;
  int64_t count_ = 0;
};

/// A measurement waiting for the worker, with its place in the push order and its arrival time.
struct QueuedImu {
  uint64_t seq = 0;
  Clock::time_point arrival;
  ImuSample sample;
};
struct QueuedFrame {
  uint64_t seq = 0;
  Clock::time_point arrival;
  int camera = 0;
  double t = 0.0;
  cv::Mat image;  ///< Empty for a tracked frame.
  std::optional<TrackedFrame> tracked;
};

}  // namespace

Status RuntimeOptions::Validate() const {
  if (max_queued_images < 1) return Status::Error("runtime.max_queued_images must be >= 1");
  if (max_queued_imu < 1) return Status::Error("runtime.max_queued_imu must be >= 1");
  if (latency_window < 1) return Status::Error("runtime.latency_window must be >= 1");
  if (pipeline_threads != 1 && pipeline_threads != 2) return Status::Error("runtime.pipeline_threads must be 1 or 2");
  return Status::Ok();
}

std::string ToString(RuntimeStage stage) {
  switch (stage) {
    case RuntimeStage::kInitializing: return "initializing";
    case RuntimeStage::kTracking: return "tracking";
    case RuntimeStage::kReset: return "reset";
    case RuntimeStage::kLost: return "lost";
  }
  return "unknown";
}

struct Runtime::Impl {
  /// The pipeline's side of the frontend thread (two threads): called on the worker.
  struct Link : FrontendLink {
    explicit Link(Impl* impl_in) : impl(impl_in) {}
    void PublishBasis(const PredictionBasis& basis) override;
    FrontendResult Take(int64_t ordinal) override;
    void Discard(int64_t ordinal) override;
    Impl* impl;
  };

  Impl(VioPipeline pipeline_in, const RuntimeOptions& options_in, std::optional<FrontendStage> stage_in)
      : options(options_in),
        pipeline(std::move(pipeline_in)),
        image_latency(options_in.latency_window),
        imu_latency(options_in.latency_window),
        frontend_stage(std::move(stage_in)),
        link(this) {}

  bool two_threads() const { return frontend_stage.has_value(); }

  Status Push(QueuedFrame frame);
  /// The worker: measurements in push order until stopped and drained, then the flush.
  void Run();
  /// The next measurement in push order; false when stopping with nothing left.
  bool Next(std::optional<QueuedImu>* imu, std::optional<QueuedFrame>* frame);
  /// Under queue_mutex: a frame of `camera` waits in the queue.
  bool NewerFrameOfCameraWaits(int camera) const;
  void ProcessImu(const QueuedImu& item);
  void ProcessFrame(QueuedFrame item);
  /// Two threads, under queue_mutex: hands an accepted frame to the stage (the worker gets a placeholder).
  void PushToStage(QueuedFrame* frame);
  /// The frontend thread: the stage's frames in order until closed and done.
  void RunFrontend();
  /// Hands the pipeline's new outputs to the callbacks and updates the health.
  void Deliver();
  /// Applies one output to the health; true when the stage or the failure changed.
  bool UpdateHealth(const PipelineFrameOutput& o, Clock::time_point now);
  RuntimeHealth Health() const;

  const RuntimeOptions options;
  RuntimeCallbacks callbacks;

  // The queues and what the pushing side counts, under queue_mutex.
  mutable std::mutex queue_mutex;
  std::condition_variable queue_cv;
  std::deque<QueuedImu> imu_queue;
  std::deque<QueuedFrame> frame_queue;
  uint64_t next_seq = 0;
  bool started = false;
  bool stop_requested = false;
  int64_t imu_pushed = 0;
  int64_t imu_refused_queue_full = 0;
  int64_t images_pushed = 0;
  int64_t images_dropped_queue_full = 0;

  // Only the worker touches the pipeline and the arrivals.
  VioPipeline pipeline;
  std::deque<std::pair<double, Clock::time_point>> frame_arrivals;

  // What health() reports from the worker's side, under state_mutex.
  mutable std::mutex state_mutex;
  RuntimeStage stage = RuntimeStage::kInitializing;
  bool ever_tracked = false;
  std::optional<Clock::time_point> last_good_wall;
  std::optional<double> last_good_t_imu;
  std::optional<double> newest_imu_t;
  std::optional<PoseCovariance> pose_covariance;
  std::string last_failure;
  RuntimeCounters worker_counters;  // the worker's fields only
  LatencyWindow image_latency;
  LatencyWindow imu_latency;
  PipelineStats pipeline_stats;
  double worker_cpu_s = 0.0;
  double worker_cpu_start_s = 0.0;  // the worker's own

  std::thread worker;
  std::once_flag stop_once;

  // Two threads: the stage and what guards it (taken after queue_mutex, never before).
  mutable std::mutex frontend_mutex;
  std::condition_variable frontend_cv;
  std::optional<FrontendStage> frontend_stage;
  bool frontend_closed = false;
  Link link;
  std::thread frontend_worker;
  std::atomic<int64_t> frontend_dropped_realtime{0};
  std::atomic<double> frontend_cpu_s{0.0};
};

void Runtime::Impl::Link::PublishBasis(const PredictionBasis& basis) {
  {
    std::lock_guard<std::mutex> lock(impl->frontend_mutex);
    impl->frontend_stage->PublishBasis(basis);
  }
  impl->frontend_cv.notify_all();
}

FrontendResult Runtime::Impl::Link::Take(int64_t ordinal) {
  std::unique_lock<std::mutex> lock(impl->frontend_mutex);
  std::optional<FrontendResult> result;
  impl->frontend_cv.wait(lock, [&] {
    result = impl->frontend_stage->TakeResult(ordinal);
    return result.has_value() || ordinal >= impl->frontend_stage->frames_added();
  });
  if (result) return std::move(*result);
  // Unreachable while the stage accepts what the pipeline accepts (the same checks).
  FrontendResult missing;
  missing.status = Status::Error("the frontend stage never took this frame");
  return missing;
}

void Runtime::Impl::Link::Discard(int64_t ordinal) {
  std::lock_guard<std::mutex> lock(impl->frontend_mutex);
  impl->frontend_stage->Discard(ordinal);
}

void Runtime::Impl::PushToStage(QueuedFrame* frame) {
  {
    std::lock_guard<std::mutex> lock(frontend_mutex);
    // The pipeline refuses what the stage does not accept; its placeholder goes on all the same.
    if (frontend_stage->Accepts(frame->camera, frame->t)) {
      if (frame->tracked) {
        frontend_stage->AddTrackedFrame(*frame->tracked);
      } else {
        frontend_stage->AddImage(frame->camera, frame->t, frame->image);
      }
      // The IMU stalled: more frames wait for it than the pipeline's queue holds (it dropped its
      // placeholders already). The oldest goes untracked.
      while (frontend_stage->waiting() > VioPipeline::kMaxQueuedFrames + options.max_queued_images &&
             frontend_stage->NewerImageWaits()) {
        frontend_stage->SkipOldest("dropped: waited for IMU beyond the queue bound");
        ++images_dropped_queue_full;
      }
    }
  }
  frontend_cv.notify_all();
  frame->image = cv::Mat();
  frame->tracked.reset();
}

void Runtime::Impl::RunFrontend() {
  const double cpu_start_s = ThreadCpuSeconds();
  std::unique_lock<std::mutex> lock(frontend_mutex);
  for (;;) {
    const auto skip = [&] { return options.realtime && !frontend_closed && frontend_stage->NewerImageWaits(); };
    frontend_cv.wait(
        lock, [&] { return frontend_stage->Ready() || skip() || (frontend_closed && frontend_stage->waiting() == 0); });
    if (skip()) {
      // Real time: a newer image of the camera waits, so this one would only add latency.
      frontend_stage->SkipOldest("skipped: a newer image waits (real-time mode)");
      ++frontend_dropped_realtime;
      frontend_cv.notify_all();
      continue;
    }
    if (!frontend_stage->Ready()) break;  // closed, every frame taken
    const FrontendStage::Job job = frontend_stage->Prepare();
    lock.unlock();
    FrontendResult result = frontend_stage->Track(job);  // the trackers only: outside the lock
    frontend_cpu_s = ThreadCpuSeconds() - cpu_start_s;
    lock.lock();
    frontend_stage->Finish(job, std::move(result));
    frontend_cv.notify_all();
  }
}

Status Runtime::Impl::Push(QueuedFrame frame) {
  std::lock_guard<std::mutex> lock(queue_mutex);
  if (stop_requested) return Status::Error("runtime: stopped; frame refused", StatusCode::kUnavailable);
  if (two_threads() && static_cast<int>(frame_queue.size()) >= options.max_queued_images) {
    // The placeholders carry the stage's ordinals: the new frame is refused rather than the oldest dropped.
    ++images_dropped_queue_full;
    return Status::Error("runtime: image queue full (" + std::to_string(options.max_queued_images) +
                             " frames): frame refused; the worker is behind",
                         StatusCode::kUnavailable);
  }
  frame.seq = next_seq++;
  if (two_threads()) PushToStage(&frame);
  frame_queue.push_back(std::move(frame));
  ++images_pushed;
  // With two threads the placeholders stay (the stage bounds the images): the ordinals must match.
  if (!two_threads() && static_cast<int>(frame_queue.size()) > options.max_queued_images) {
    frame_queue.pop_front();
    ++images_dropped_queue_full;
  }
  queue_cv.notify_one();
  return Status::Ok();
}

bool Runtime::Impl::NewerFrameOfCameraWaits(int camera) const {
  return std::any_of(frame_queue.begin(), frame_queue.end(),
                     [camera](const QueuedFrame& f) { return f.camera == camera; });
}

bool Runtime::Impl::Next(std::optional<QueuedImu>* imu, std::optional<QueuedFrame>* frame) {
  std::unique_lock<std::mutex> lock(queue_mutex);
  for (;;) {
    queue_cv.wait(lock, [&] { return stop_requested || !imu_queue.empty() || !frame_queue.empty(); });
    if (imu_queue.empty() && frame_queue.empty()) return false;
    const bool imu_first =
        !imu_queue.empty() && (frame_queue.empty() || imu_queue.front().seq < frame_queue.front().seq);
    if (imu_first) {
      *imu = std::move(imu_queue.front());
      imu_queue.pop_front();
      return true;
    }
    QueuedFrame next = std::move(frame_queue.front());
    frame_queue.pop_front();
    // Real time: a newer frame of the same camera waits, so this one would only add latency. Not
    // while stopping, where everything accepted is processed.
    if (options.realtime && !two_threads() && !stop_requested && NewerFrameOfCameraWaits(next.camera)) {
      lock.unlock();
      {
        std::lock_guard<std::mutex> state_lock(state_mutex);
        ++worker_counters.images_dropped_realtime;
      }
      lock.lock();
      continue;
    }
    *frame = std::move(next);
    return true;
  }
}

void Runtime::Impl::Run() {
  worker_cpu_start_s = ThreadCpuSeconds();
  for (;;) {
    std::optional<QueuedImu> imu;
    std::optional<QueuedFrame> frame;
    if (!Next(&imu, &frame)) break;
    if (imu) ProcessImu(*imu);
    if (frame) ProcessFrame(std::move(*frame));
  }
  pipeline.Flush();
  Deliver();
}

void Runtime::Impl::ProcessImu(const QueuedImu& item) {
  const Status status = pipeline.AddImu(item.sample);
  std::optional<PropagatedState> propagated;
  if (pipeline.tracking() && pipeline.propagated() && pipeline.propagated()->t_imu == item.sample.t) {
    propagated = pipeline.propagated();
  }
  {
    std::lock_guard<std::mutex> lock(state_mutex);
    if (!status.ok()) {
      ++worker_counters.imu_refused_by_pipeline;
    } else {
      newest_imu_t = item.sample.t;
    }
  }
  // The frames this sample released first: the state below was propagated from the newest of them.
  Deliver();
  if (propagated) {
    if (callbacks.on_propagated) callbacks.on_propagated(*propagated);
    const double ms = MsBetween(item.arrival, Clock::now());
    std::lock_guard<std::mutex> lock(state_mutex);
    ++worker_counters.propagated_out;
    imu_latency.Add(ms);
  }
}

void Runtime::Impl::ProcessFrame(QueuedFrame item) {
  const Status status = two_threads()  ? pipeline.AddExternalFrame(item.camera, item.t)
                        : item.tracked ? pipeline.AddTrackedFrame(*item.tracked)
                                       : pipeline.AddImage(item.camera, item.t, item.image);
  if (status.ok()) {
    frame_arrivals.emplace_back(item.t, item.arrival);
  } else {
    std::lock_guard<std::mutex> lock(state_mutex);
    ++worker_counters.images_refused_by_pipeline;
    last_failure = "frame refused: " + status.message();
  }
  Deliver();
}

bool Runtime::Impl::UpdateHealth(const PipelineFrameOutput& o, Clock::time_point now) {
  const RuntimeStage old_stage = stage;
  const std::string old_failure = last_failure;
  ++worker_counters.frames_out;
  switch (o.stage) {
    case PipelineStage::kTracking:
    case PipelineStage::kInitializing:
      if (o.estimate) {
        stage = RuntimeStage::kTracking;
        ever_tracked = true;
        last_good_wall = now;
        last_good_t_imu = o.estimate->t_imu;
        pose_covariance = o.estimate->pose_covariance;
      } else {
        pose_covariance.reset();
        stage = ever_tracked ? RuntimeStage::kLost : RuntimeStage::kInitializing;
      }
      break;
    case PipelineStage::kReset:
      stage = RuntimeStage::kReset;
      pose_covariance.reset();
      ++worker_counters.resets;
      last_failure = "estimator failed (" + ToString(o.estimator_failure) + "): " + o.message;
      break;
    case PipelineStage::kRejected: last_failure = "frame rejected: " + o.message; break;
  }
  // The arrival of this frame: older ones gave no output (refused before the queue).
  while (!frame_arrivals.empty() && frame_arrivals.front().first < o.t_cam - kSameStampTolerance) {
    frame_arrivals.pop_front();
  }
  if (!frame_arrivals.empty() && std::abs(frame_arrivals.front().first - o.t_cam) <= kSameStampTolerance) {
    if (o.estimate) image_latency.Add(MsBetween(frame_arrivals.front().second, now));
    frame_arrivals.pop_front();
  }
  return stage != old_stage || last_failure != old_failure;
}

void Runtime::Impl::Deliver() {
  std::vector<PipelineFrameOutput> outputs = pipeline.TakeOutputs();
  const double cpu_s = ThreadCpuSeconds() - worker_cpu_start_s + frontend_cpu_s;
  {
    std::lock_guard<std::mutex> lock(state_mutex);
    pipeline_stats = pipeline.stats();
    worker_cpu_s = cpu_s;
  }
  for (const PipelineFrameOutput& o : outputs) {
    // The frame is out when its callback is called: the latency ends here.
    const Clock::time_point now = Clock::now();
    bool changed = false;
    {
      std::lock_guard<std::mutex> lock(state_mutex);
      changed = UpdateHealth(o, now);
    }
    if (callbacks.on_frame) callbacks.on_frame(o);
    if (changed && callbacks.on_health) callbacks.on_health(Health());
  }
}

RuntimeHealth Runtime::Impl::Health() const {
  RuntimeHealth h;
  {
    std::lock_guard<std::mutex> lock(state_mutex);
    h.stage = stage;
    if (last_good_wall) {
      h.seconds_since_good_estimate = std::chrono::duration<double>(Clock::now() - *last_good_wall).count();
    }
    h.last_good_t_imu = last_good_t_imu;
    h.newest_imu_t = newest_imu_t;
    h.last_failure = last_failure;
    h.pose_covariance = pose_covariance;
    h.counters = worker_counters;
    h.counters.images_dropped_realtime += frontend_dropped_realtime;
    h.image_to_pose = image_latency.Summary();
    h.imu_to_propagated = imu_latency.Summary();
    h.worker_cpu_s = worker_cpu_s;
  }
  std::lock_guard<std::mutex> lock(queue_mutex);
  h.image_queue_depth = static_cast<int>(frame_queue.size());
  h.imu_queue_depth = static_cast<int>(imu_queue.size());
  h.counters.imu_pushed = imu_pushed;
  h.counters.imu_refused_queue_full = imu_refused_queue_full;
  h.counters.images_pushed = images_pushed;
  h.counters.images_dropped_queue_full = images_dropped_queue_full;
  return h;
}

StatusOr<std::unique_ptr<Runtime>> Runtime::Create(const PipelineOptions& pipeline_options,
                                                   const PipelineSensors& sensors, const RuntimeOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (options.pipeline_threads == 2 && pipeline_options.staging.frontend_prediction_lag < 1) {
    return Status::Error("runtime.pipeline_threads 2 needs staging.frontend_prediction_lag >= 1 (it is " +
                         std::to_string(pipeline_options.staging.frontend_prediction_lag) + ")");
  }
  StatusOr<VioPipeline> pipeline = VioPipeline::Create(pipeline_options, sensors);
  if (!pipeline.ok()) return pipeline.status();
  std::optional<FrontendStage> stage;
  if (options.pipeline_threads == 2) {
    StatusOr<FrontendStage> created = FrontendStage::Create(pipeline_options, sensors);
    if (!created.ok()) return created.status();
    stage = std::move(created).value();
  }
  auto impl = std::make_unique<Impl>(std::move(pipeline).value(), options, std::move(stage));
  if (impl->two_threads()) {
    if (Status s = impl->pipeline.SetExternalFrontend(&impl->link); !s.ok()) return s;
  }
  return std::unique_ptr<Runtime>(new Runtime(std::move(impl)));
}

Runtime::Runtime(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Runtime::~Runtime() { Stop(); }

Status Runtime::SetCallbacks(RuntimeCallbacks callbacks) {
  std::lock_guard<std::mutex> lock(impl_->queue_mutex);
  if (impl_->started || impl_->stop_requested) {
    return Status::Error("runtime: SetCallbacks() only before Start()", StatusCode::kUnavailable);
  }
  impl_->callbacks = std::move(callbacks);
  return Status::Ok();
}

Status Runtime::Start() {
  std::lock_guard<std::mutex> lock(impl_->queue_mutex);
  if (impl_->started) return Status::Error("runtime: already started", StatusCode::kUnavailable);
  if (impl_->stop_requested) return Status::Error("runtime: stopped; create a new one", StatusCode::kUnavailable);
  impl_->started = true;
  if (impl_->two_threads()) impl_->frontend_worker = std::thread([impl = impl_.get()] { impl->RunFrontend(); });
  impl_->worker = std::thread([impl = impl_.get()] { impl->Run(); });
  return Status::Ok();
}

void Runtime::Stop() {
  std::call_once(impl_->stop_once, [this] {
    bool started = false;
    {
      std::lock_guard<std::mutex> lock(impl_->queue_mutex);
      impl_->stop_requested = true;
      started = impl_->started;
    }
    if (impl_->two_threads()) {
      // Every accepted frame and sample is in the stage: its frames no longer wait for IMU.
      {
        std::lock_guard<std::mutex> lock(impl_->frontend_mutex);
        impl_->frontend_closed = true;
        impl_->frontend_stage->Close();
      }
      impl_->frontend_cv.notify_all();
      if (!started) impl_->frontend_worker = std::thread([impl = impl_.get()] { impl->RunFrontend(); });
    }
    impl_->queue_cv.notify_all();
    if (started) {
      impl_->worker.join();
    } else {
      impl_->Run();  // nothing else touches the pipeline: drain on this thread
    }
    if (impl_->frontend_worker.joinable()) impl_->frontend_worker.join();
  });
}

Status Runtime::PushImu(const ImuSample& sample) {
  Impl& p = *impl_;
  const Clock::time_point arrival = Clock::now();
  std::lock_guard<std::mutex> lock(p.queue_mutex);
  if (p.stop_requested) return Status::Error("runtime: stopped; IMU sample refused", StatusCode::kUnavailable);
  if (static_cast<int>(p.imu_queue.size()) >= p.options.max_queued_imu) {
    ++p.imu_refused_queue_full;
    return Status::Error("runtime: IMU queue full (" + std::to_string(p.options.max_queued_imu) +
                             " samples): sample refused; the worker is behind",
                         StatusCode::kUnavailable);
  }
  p.imu_queue.push_back({p.next_seq++, arrival, sample});
  ++p.imu_pushed;
  if (p.two_threads()) {
    {
      std::lock_guard<std::mutex> stage_lock(p.frontend_mutex);
      (void)p.frontend_stage->AddImu(sample);  // refused there exactly when the pipeline refuses it
    }
    p.frontend_cv.notify_all();
  }
  p.queue_cv.notify_one();
  return Status::Ok();
}

Status Runtime::PushImage(double t_cam, const cv::Mat& image) { return PushImage(0, t_cam, image); }

Status Runtime::PushImage(int camera, double t_cam, const cv::Mat& image) {
  QueuedFrame frame;
  frame.arrival = Clock::now();
  frame.camera = camera;
  frame.t = t_cam;
  frame.image = image.clone();  // on the caller's thread, outside the lock
  return impl_->Push(std::move(frame));
}

Status Runtime::PushTrackedFrame(const TrackedFrame& frame) {
  if (impl_->two_threads()) {
    for (const FeatureObservation& f : frame.features) {
      if (f.camera != frame.camera) {
        return Status::Error("runtime: feature " + std::to_string(f.id) + " names camera " + std::to_string(f.camera) +
                             ", its frame camera " + std::to_string(frame.camera));
      }
    }
  }
  QueuedFrame queued;
  queued.arrival = Clock::now();
  queued.camera = frame.camera;
  queued.t = frame.t;
  queued.tracked = frame;
  return impl_->Push(std::move(queued));
}

RuntimeHealth Runtime::health() const { return impl_->Health(); }

int Runtime::queued_images() const {
  std::lock_guard<std::mutex> lock(impl_->queue_mutex);
  return static_cast<int>(impl_->frame_queue.size());
}

PipelineStats Runtime::pipeline_stats() const {
  std::lock_guard<std::mutex> lock(impl_->state_mutex);
  return impl_->pipeline_stats;
}

}  // namespace vio
