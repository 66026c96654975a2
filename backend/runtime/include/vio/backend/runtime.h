#pragma once
// vio::Runtime: a VioPipeline on a worker thread, for embedding (a companion computer's camera and
// IMU drivers push from their own threads; the estimate comes back through callbacks).
//
// Threads. PushImu / PushImage / PushTrackedFrame may be called from any thread, before or after
// Start(); they copy their input (the image's pixels are cloned on the caller's thread, outside the
// lock) and hold the queue lock only for one insert. Start() starts the one worker thread; it feeds
// the measurements to its own VioPipeline in push order (a sequence number across the two queues),
// so that a run where nothing is dropped gives exactly what VioPipeline gives fed in that order.
// Callbacks run on the worker thread, outside every lock of the runtime; they must not call Stop()
// (they may call health() and the Push functions).
//
// Drop policy (every drop counted in RuntimeCounters):
//   * images: a bounded queue (RuntimeOptions::max_queued_images); pushing onto a full one drops
//     the oldest queued image. In real-time mode (RuntimeOptions::realtime) the worker also skips an
//     image when a newer one is already waiting, so that it stays at most one frame behind.
//   * IMU: never dropped silently. Pushing onto a full IMU queue refuses the sample with a
//     kUnavailable Status to the caller and counts it; the caller decides (the estimator then sees
//     a gap).
// Stop() (and the destructor) processes everything queued, flushes the pipeline, delivers every
// output and joins the worker: no thread is left and no accepted measurement is lost.
//
// Two threads (RuntimeOptions::pipeline_threads 2; staging.frontend_prediction_lag L >= 1, one
// camera): a frontend thread runs the FrontendStage (vio/backend/frontend_stage.h) while the worker
// runs the rest of the pipeline, so that the frontend of frames k+1 .. k+L overlaps the estimator's
// step of frame k.
// The push functions feed the stage directly (its own IMU copy and the images, under a second
// lock) and queue a placeholder per frame for the worker, whose pipeline takes each frame's
// frontend result when it processes the frame (VioPipeline::SetExternalFrontend). A run where
// nothing is dropped gives exactly what one thread gives with the same options (VioPipeline with
// its own stage fed in push order). Then max_queued_images bounds the placeholders waiting for
// the worker, and pushing onto a full queue refuses the new frame (kUnavailable, counted in
// images_dropped_queue_full) instead of dropping the oldest (the placeholders carry the stage's
// ordinals); a frame skipped in real-time mode (by the frontend thread), or dropped by the stage
// when the IMU stalled for longer than VioPipeline::kMaxQueuedFrames frames, still gets a kRejected
// output, as its placeholder is in the pipeline's queue. Stop() closes the stage
// (the frontend no longer waits for IMU), drains both threads and joins them.
//
// Two runtimes share nothing (no globals): each owns its pipeline, queues and threads.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vio/backend/pipeline.h"
#include "vio/backend/pipeline_options.h"
#include "vio/core/estimator_interface.h"
#include "vio/core/imu.h"
#include "vio/core/status.h"
#include "vio/core/tracked_frame.h"

namespace vio {

struct RuntimeOptions {
  /// Images waiting for the worker; pushing onto a full queue drops the oldest (4 = 0.2 s at 20 Hz).
  int max_queued_images = 4;
  /// IMU samples waiting for the worker; a full queue refuses the sample (2000 = 10 s at 200 Hz).
  int max_queued_imu = 2000;
  /// Real-time mode: skip a queued image when a newer one waits (stay current rather than behind).
  bool realtime = false;
  /// Latency samples kept for the median / p99 (the newest ones).
  int latency_window = 10000;
  /// 1: one worker runs the whole pipeline. 2: the frontend runs on a thread of its own (needs
  /// PipelineOptions::staging.frontend_prediction_lag >= 1 and one camera).
  int pipeline_threads = 1;

  Status Validate() const;
};

/// Where the estimate stands.
enum class RuntimeStage {
  kInitializing,  ///< Not tracked yet since Start().
  kTracking,      ///< The newest frame gave an estimate.
  kReset,         ///< The estimator failed at the newest frame; it re-initializes from the next one.
  kLost,          ///< Tracked before, re-initializing after a reset.
};
/// "initializing" / "tracking" / "reset" / "lost".
std::string ToString(RuntimeStage stage);

/// Everything the runtime dropped or refused, and what it delivered, since Create().
struct RuntimeCounters {
  int64_t imu_pushed = 0;                  ///< Accepted into the queue.
  int64_t imu_refused_queue_full = 0;      ///< Refused by PushImu: the IMU queue was full.
  int64_t imu_refused_by_pipeline = 0;     ///< Accepted, then refused by the pipeline (non-finite, out of order).
  int64_t images_pushed = 0;               ///< Accepted into the queue (images and tracked frames).
  int64_t images_dropped_queue_full = 0;   ///< Oldest image dropped to make room.
  int64_t images_dropped_realtime = 0;     ///< Skipped by the real-time mode (a newer one waited).
  int64_t images_refused_by_pipeline = 0;  ///< Refused by the pipeline (non-finite or non-increasing stamp).
  int64_t frames_out = 0;                  ///< Frame outputs delivered (one per frame the pipeline took).
  int64_t propagated_out = 0;              ///< IMU-rate states delivered.
  int64_t resets = 0;                      ///< Estimator failures (the MAVLink reset_counter).
};

/// Median and 99th percentile of a latency over the newest RuntimeOptions::latency_window samples.
struct LatencySummary {
  int64_t count = 0;  ///< Samples measured since Create() (the window holds the newest).
  double median_ms = 0.0;
  double p99_ms = 0.0;
};

struct RuntimeHealth {
  RuntimeStage stage = RuntimeStage::kInitializing;
  /// Wall-clock seconds since the last frame with an estimate (at the health() call); unset before one.
  std::optional<double> seconds_since_good_estimate;
  /// The last good estimate's IMU time (s) and that of the newest IMU sample taken by the worker.
  std::optional<double> last_good_t_imu;
  std::optional<double> newest_imu_t;
  int image_queue_depth = 0;
  int imu_queue_depth = 0;
  /// The last estimator failure or frame rejection, in words (empty before any). A rejected frame
  /// leaves the stage as it was.
  std::string last_failure;
  /// Covariance of the newest estimate's pose (vio::PoseCovariance: [dtheta, dp], rotation error in
  /// the body frame); unset while not tracking or when the estimator gives none (the sliding window).
  std::optional<PoseCovariance> pose_covariance;
  RuntimeCounters counters;
  /// Image pushed -> its frame's estimate delivered (frames with an estimate only).
  LatencySummary image_to_pose;
  /// IMU sample pushed -> its propagated state delivered.
  LatencySummary imu_to_propagated;
  /// Processor time of the worker thread so far (s): what the runtime costs, whatever else loads
  /// the machine (the latencies above are wall-clock). With two threads, both together.
  double worker_cpu_s = 0.0;
};

/// Called on the worker thread; any may be empty.
struct RuntimeCallbacks {
  /// The IMU-rate state: once tracking, one per IMU sample, stamped with that sample's IMU time.
  std::function<void(const PropagatedState&)> on_propagated;
  /// Every frame the pipeline took, in order (the estimate set while tracking).
  std::function<void(const PipelineFrameOutput&)> on_frame;
  /// When the stage or the last failure changes.
  std::function<void(const RuntimeHealth&)> on_health;
};

class Runtime {
 public:
  /// Checks the options and builds the pipeline; the worker starts with Start().
  static StatusOr<std::unique_ptr<Runtime>> Create(const PipelineOptions& pipeline_options,
                                                   const PipelineSensors& sensors, const RuntimeOptions& options);
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;
  /// Stop().
  ~Runtime();

  /// Only before Start(): an error once the worker runs.
  Status SetCallbacks(RuntimeCallbacks callbacks);
  /// Starts the worker thread; an error when already started or stopped.
  Status Start();
  /// Processes what is queued, flushes the pipeline, delivers every output, joins the worker (when
  /// never started, does the same on the caller's thread). Idempotent; later pushes are refused
  /// (kUnavailable).
  void Stop();

  /// A sample in IMU time (s); kUnavailable when the IMU queue is full or the runtime stopped.
  Status PushImu(const ImuSample& sample);
  /// An 8-bit grey image of camera `camera` (index into PipelineSensors::cameras) at camera time
  /// t_cam (s); the pixels are copied. A bad camera index is the pipeline's to refuse (counted).
  Status PushImage(int camera, double t_cam, const cv::Mat& image);
  /// Camera 0's image.
  Status PushImage(double t_cam, const cv::Mat& image);
  /// A frame already tracked (e.g. from a simulator); same queue and policy as images. With two
  /// threads a feature naming another camera than the frame is refused here (kInvalidArgument).
  Status PushTrackedFrame(const TrackedFrame& frame);

  /// A snapshot; callable from any thread.
  RuntimeHealth health() const;
  /// Images (with two threads: their placeholders) waiting for the worker; cheaper than
  /// health(): for a producer that waits for room, e.g. a dataset replay as fast as it goes.
  int queued_images() const;
  /// The pipeline's counts; callable from any thread.
  PipelineStats pipeline_stats() const;

 private:
  struct Impl;
  explicit Runtime(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vio
