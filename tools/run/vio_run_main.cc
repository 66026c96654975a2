// vio_run: the whole pipeline (frontend, initializer, the chosen estimator) on an EuRoC ASL
// sequence.
//
//   vio_run --dataset DIR --out DIR [--config FILE] [--backend window|msckf] [--cameras cam0,...]
//           [--time_shift_ms X] [--max_seconds S] [--prefetch_images N] [--pipeline_threads 1|2]
//           [--frontend_prediction_lag 0..16] [--max_solver_time_s S]
//
// Images are decoded N ahead on a worker thread (default 4), as a camera driver would hand them
// over decoded; --prefetch_images 0 decodes them on the pipeline's thread (the one-core figure).
// --pipeline_threads 1 (default) runs the pipeline on the replay's thread; 2 runs it in a
// vio::Runtime with the frontend on a thread of its own (the frontends of frames k+1 .. k+L while the
// estimator takes frame k), which needs staging.frontend_prediction_lag L >= 1 and sets 12 when the
// config has 0; the replay waits for room in the runtime's queues (--max_queued_images,
// --max_queued_imu), so nothing is dropped and the outputs equal those of --pipeline_threads 1 with
// the same --frontend_prediction_lag. summary.json's speed
// section has the frames per second of the whole run and the image-in to pose-out latency (from the
// image's hand-over to the pipeline to its output, frames with an estimate). --replay_rate R hands
// the measurements over at R x real time (1: as live sensors, the latency of a live system: the
// wait for the IMU that covers the exposure plus processing, counted from when the image was due,
// so that a replay falling behind counts its backlog); 0 (default) as fast as the pipeline takes
// them, where the latency holds the queueing of the replay.
// Uses imu0 and the cameras of --cameras (default cam0; the first listed is the base camera 0 of
// the pipeline; the sliding window is monocular and refuses more than one). --backend overrides
// the config's `estimator:` key. --time_shift_ms adds X ms to every camera stamp on the fly, which changes
// the true td by -X ms (vio/core/time.h). Missing or unreadable images are reported and skipped.
// Writes into --out (calibration.csv and timing.csv as the frames come, so memory stays flat and
// a run stopped midway keeps them up to its last frame; the rest at the end):
//   trajectory.tum, trajectory.csv   T_w_b at the IMU time of each frame's state (t_cam + td); the
//                                    CSV has EuRoC's 17 groundtruth columns (p, q wxyz, v, bg, ba)
//   trajectory_aligned.tum           the same, SE(3)-aligned to the groundtruth (when present)
//   calibration.csv                  per tracked frame and camera: t, segment, camera (cam0, ...),
//                                    td_ms, q_b_c (xyzw), p_b_c, intrinsics (camera.h order, space-
//                                    separated; empty unless the estimator refines them)
//   timing.csv                       per frame: stage, wall-clock ms of each stage, then the pipeline
//                                    thread's CPU ms of the frontend, estimator, solve and frame, landmarks
//                                    and solver iterations
//   summary.json                     init time, resets, final calibration, speed (x real time of the
//                                    whole run, and of the pipeline alone without image decoding;
//                                    image_read_ms_mean: the pipeline thread's wait for each image),
//                                    memory (peak, and per minute of data: peak and current RSS,
//                                    the part of it this recorder's arrays hold,
//                                    per-frame wall and processor time), faults (every input
//                                    problem counted by kind: rejected IMU rows and samples with
//                                    reasons, missing / unreadable images, dropped frames, IMU gaps
//                                    and those bridged, frames without features, rejections by
//                                    stage, resets and world-frame continuations), and with
//                                    groundtruth ATE/RPE and calibration errors
// Truth for the calibration errors: the simulator's truth.yaml (time shifts by vio_timeshift
// followed) when present, else cam0/sensor.yaml; --time_shift_ms moves its td by -X ms.
// After an estimator reset the pipeline re-initializes; the top-level evaluation is that of the
// longest tracking segment, `evaluation_whole_run` that of the whole trajectory under one
// alignment (the pipeline continues the previous world frame after a reset, RecoveryOptions).

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/core.hpp>

#include "vio/backend/pipeline.h"
#include "vio/backend/runtime.h"
#include "vio/core/so3.h"
#include "vio/core/stats.h"
#include "vio/core/time.h"
#include "vio/eval/evaluate.h"
#include "vio/io/dataset_player.h"
#include "vio/io/euroc.h"
#include "vio/io/json.h"
#include "vio/io/options_pipeline.h"
#include "vio/io/process.h"
#include "vio/io/trajectory.h"
#include "vio/run/run_outputs.h"
#include "vio/sim/output.h"

DEFINE_string(dataset, "", "EuRoC ASL folder (holding mav0/ or mav0 itself)");
DEFINE_string(out, "", "Output folder (created)");
DEFINE_string(config, "", "Pipeline YAML (configs/euroc_mono.yaml layout); code defaults when empty");
DEFINE_string(backend, "", "Estimator: window | msckf; overrides the config's `estimator:` (empty: the config's)");
DEFINE_string(cameras, "cam0",
              "Dataset cameras to use, comma-separated (cam0,cam1,...); the first is the pipeline's camera 0");
DEFINE_double(time_shift_ms, 0.0, "Added to every camera stamp (ms); the true td changes by minus this");
DEFINE_double(max_seconds, 0.0, "Stop after this much camera data (s); 0 = the whole sequence");
/// --pipeline_threads 2's lag when the config has none. The frontend thread runs at most this many
/// frames ahead of the estimator; the initializer's attempts (35-100 ms of one core) outlast a few
/// frames' frontend steps, so a shallow lag idles that thread through each of them. On the default
/// sequence (2 cores, ten interleaved repeats) the throughput over one thread rose from 1.49x with
/// lag 3 to 1.69x with 12 (ratio of the medians; README, "Two cores").
constexpr int kTwoThreadLag = 12;

DEFINE_double(progress_every_s, 5.0, "Log a progress line every this many seconds of data");
DEFINE_int32(opencv_threads, 1, "OpenCV worker threads (1 = the single-core figure)");
DEFINE_int32(prefetch_images, 4,
             "Images decoded ahead on a worker thread (0 = decode on the pipeline's thread: the single-core figure)");
DEFINE_int32(pipeline_threads, 1,
             "1: the pipeline on the replay's thread; 2: a vio::Runtime with the frontend on its own thread (sets "
             "staging.frontend_prediction_lag 12 when it is 0)");
DEFINE_int32(frontend_prediction_lag, -1, "staging.frontend_prediction_lag: 0 to 16; -1 = the config's");
DEFINE_double(max_solver_time_s, -1.0,
              "backend.estimator.max_solver_time_s: wall-clock cap per solve (s), 0 = none, so that the "
              "machine's load cannot change the result; -1 = the config's");
DEFINE_int32(max_queued_images, 0,
             "--pipeline_threads 2: frames waiting for the worker before the replay waits; 0 = the lag + 2, so that "
             "the frontend thread can run its whole lag ahead");
DEFINE_int32(max_queued_imu, 400,
             "--pipeline_threads 2: IMU samples waiting for the worker before the replay waits (400: 2 s at 200 Hz, "
             "enough for the frontend's lead of up to 16 frames plus td)");
DEFINE_double(replay_rate, 0.0,
              "Measurements handed over at this multiple of real time (1 = as a live sensor; the latency figure); 0 = "
              "as fast as the pipeline takes them");

namespace {

namespace fs = std::filesystem;
using vio::Status;
using vio::StatusOr;
using Clock = std::chrono::steady_clock;
using vio::run::RunRecorder;
using vio::run::Segment;

/// |td error| below which the time offset counts as converged (ms), as in the target.
constexpr double kTdConvergedMs = 1.0;

/// The true calibration of camera 0 with the applied camera-stamp shift (s) taken into td.
StatusOr<vio::sim::CameraTruth> ReadTruth(const vio::io::EurocDataset& dataset, const std::string& root,
                                          double shift_s) {
  StatusOr<vio::sim::CameraTruth> truth = vio::sim::LookupCameraTruth(root, dataset.calibration().cameras[0]);
  if (truth.ok()) (*truth).td -= shift_s;
  return truth;
}

/// "cam0,cam2" -> {0, 2}: dataset camera indices, each named camN once.
StatusOr<std::vector<int>> ParseCameraList(const std::string& text) {
  std::vector<int> cameras;
  std::stringstream stream(text);
  std::string name;
  while (std::getline(stream, name, ',')) {
    int index = -1;
    size_t used = 0;
    if (name.rfind("cam", 0) == 0 && name.size() > 3 && std::isdigit(static_cast<unsigned char>(name[3]))) {
      index = std::stoi(name.substr(3), &used);
    }
    if (index < 0 || used + 3 != name.size())
      return Status::Error("'" + name + "' is not a camera name (cam0, cam1, ...)");
    if (std::find(cameras.begin(), cameras.end(), index) != cameras.end()) {
      return Status::Error(name + " is listed twice");
    }
    cameras.push_back(index);
  }
  if (cameras.empty()) return Status::Error("no camera listed (e.g. cam0 or cam0,cam1)");
  return cameras;
}

vio::io::Json CameraNamesJson(const std::vector<std::string>& names) {
  vio::io::Json json = vio::io::Json::Array();
  for (const std::string& name : names) json.Append(vio::io::Json(name));
  return json;
}

vio::io::Json Vector(const Eigen::Vector3d& v) { return vio::io::Json::Array({v.x(), v.y(), v.z()}); }
vio::io::Json QuaternionXyzw(const Eigen::Quaterniond& q) { return vio::io::Json::Array({q.x(), q.y(), q.z(), q.w()}); }

/// --replay_rate: waits until the wall clock reaches a measurement's data time (from the first one).
class Pacer {
 public:
  /// The time the measurement was due (now without pacing): a late one (the replay is behind) is
  /// not waited for, and the latency counts from when it was due.
  Clock::time_point Wait(double t) {
    if (!(FLAGS_replay_rate > 0.0)) return Clock::now();
    if (!first_) first_ = std::make_pair(t, Clock::now());
    const Clock::time_point due =
        first_->second + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>((t - first_->first) / FLAGS_replay_rate));
    std::this_thread::sleep_until(due);
    return due;
  }

 private:
  std::optional<std::pair<double, Clock::time_point>> first_;
};

/// Image hand-over to output of each frame with an estimate (ms): the image-in to pose-out latency.
class LatencyMeter {
 public:
  void ImageIn(double t_cam, Clock::time_point at) { in_.emplace_back(t_cam, at); }
  void Out(const vio::PipelineFrameOutput& o, Clock::time_point at) {
    while (!in_.empty() && in_.front().first < o.t_cam - 1e-6) in_.pop_front();  // refused before the queue
    if (in_.empty() || std::abs(in_.front().first - o.t_cam) > 1e-6) return;
    if (o.estimate) ms_.push_back(std::chrono::duration<double, std::milli>(at - in_.front().second).count());
    in_.pop_front();
  }
  const std::vector<double>& ms() const { return ms_; }

 private:
  std::deque<std::pair<double, Clock::time_point>> in_;
  std::vector<double> ms_;
};

/// The pipeline as the dataset player's consumer; its outputs go to the recorder as they come.
class PipelineConsumer : public vio::io::PlaybackConsumer {
 public:
  PipelineConsumer(vio::VioPipeline* pipeline, RunRecorder* recorder, LatencyMeter* latency)
      : pipeline_(pipeline), recorder_(recorder), latency_(latency) {}
  Status AddImu(const vio::ImuSample& sample) override {
    pacer_.Wait(sample.t);
    return pipeline_->AddImu(sample);
  }
  Status AddImage(int camera, double t_cam, const cv::Mat& image) override {
    const Clock::time_point due = pacer_.Wait(t_cam);
    if (camera == 0) latency_->ImageIn(t_cam, due);
    return pipeline_->AddImage(camera, t_cam, image);
  }
  void AfterMeasurement() override {
    const Clock::time_point now = Clock::now();
    for (const vio::PipelineFrameOutput& o : pipeline_->TakeOutputs()) {
      if (o.camera == 0) latency_->Out(o, now);
      recorder_->Add(o);
    }
  }

 private:
  vio::VioPipeline* pipeline_;
  RunRecorder* recorder_;
  LatencyMeter* latency_;
  Pacer pacer_;
};

/// A vio::Runtime (--pipeline_threads 2) as the player's consumer: waits for room in its queues
/// (nothing dropped); the outputs come on the runtime's worker and go to the recorder here.
class RuntimeConsumer : public vio::io::PlaybackConsumer {
 public:
  RuntimeConsumer(RunRecorder* recorder, LatencyMeter* latency) : recorder_(recorder), latency_(latency) {}
  Status Attach(vio::Runtime* runtime, int max_queued_images) {
    runtime_ = runtime;
    max_queued_images_ = max_queued_images;
    vio::RuntimeCallbacks callbacks;
    callbacks.on_frame = [this](const vio::PipelineFrameOutput& o) {
      const Clock::time_point now = Clock::now();
      std::lock_guard<std::mutex> lock(mutex_);
      delivered_.emplace_back(o, now);
    };
    return runtime->SetCallbacks(std::move(callbacks));
  }
  Status AddImu(const vio::ImuSample& sample) override {
    pacer_.Wait(sample.t);
    for (;;) {
      Status pushed = runtime_->PushImu(sample);
      if (pushed.code() != vio::StatusCode::kUnavailable) return pushed;
      std::this_thread::sleep_for(kRoomPoll);  // the IMU queue is full
    }
  }
  Status AddImage(int camera, double t_cam, const cv::Mat& image) override {
    const Clock::time_point due = pacer_.Wait(t_cam);
    while (runtime_->queued_images() >= max_queued_images_) std::this_thread::sleep_for(kRoomPoll);
    if (camera == 0) latency_->ImageIn(t_cam, due);
    return runtime_->PushImage(camera, t_cam, image);
  }
  void AfterMeasurement() override {
    std::vector<std::pair<vio::PipelineFrameOutput, Clock::time_point>> delivered;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      delivered.swap(delivered_);
    }
    for (const auto& [o, at] : delivered) {
      if (o.camera == 0) latency_->Out(o, at);
      recorder_->Add(o);
    }
  }

 private:
  static constexpr std::chrono::microseconds kRoomPoll{200};

  RunRecorder* recorder_;
  LatencyMeter* latency_;
  vio::Runtime* runtime_ = nullptr;
  int max_queued_images_ = 1;
  Pacer pacer_;
  std::mutex mutex_;
  std::vector<std::pair<vio::PipelineFrameOutput, Clock::time_point>> delivered_;
};

/// The segment with the most poses; nullptr when nothing was tracked.
const Segment* LongestSegment(const std::vector<Segment>& segments) {
  const Segment* best = nullptr;
  for (const Segment& s : segments) {
    if (best == nullptr || s.poses.size() > best->poses.size()) best = &s;
  }
  return best;
}

/// Data time (s after the segment's first state) from which |td error| stays below the threshold.
std::optional<double> TdConvergedAfter(const Segment& segment, double true_td) {
  std::optional<double> since;
  for (const vio::run::TdSample& e : segment.td) {
    if (std::abs(e.td - true_td) * 1e3 < kTdConvergedMs) {
      if (!since) since = e.t_cam - segment.td.front().t_cam;
    } else {
      since.reset();
    }
  }
  return since;
}

vio::io::Json OptionalNumber(const std::optional<double>& v) { return v ? vio::io::Json(*v) : vio::io::Json(); }

vio::io::Json StageTimes(const vio::run::StageSamples& t) {
  vio::io::Json json = vio::io::Json::Object();
  json.Set("frame_total_ms_median", vio::Percentile(t.total, 0.5))
      .Set("frame_total_ms_p99", vio::Percentile(t.total, 0.99))
      .Set("frontend_ms_median", vio::Percentile(t.frontend, 0.5))
      .Set("initializer_ms_median", vio::Percentile(t.initializer, 0.5))
      .Set("initializer_ms_p99", vio::Percentile(t.initializer, 0.99))
      .Set("estimator_ms_median", vio::Percentile(t.estimator, 0.5))
      .Set("estimator_ms_p99", vio::Percentile(t.estimator, 0.99))
      .Set("solve_ms_median", vio::Percentile(t.solve, 0.5))
      .Set("solve_ms_p99", vio::Percentile(t.solve, 0.99))
      .Set("marginalization_ms_median", vio::Percentile(t.marginalization, 0.5));
  return json;
}

/// Camera 0's calibration and the biases.
vio::io::Json CalibrationJson(const vio::EstimatorFrameOutput& e) {
  const vio::CameraEstimate& c = e.camera0();
  vio::io::Json json = vio::io::Json::Object();
  json.Set("td_ms", c.td * 1e3)
      .Set("q_b_c_xyzw", QuaternionXyzw(c.T_b_c.q()))
      .Set("p_b_c_m", Vector(c.T_b_c.p()))
      .Set("bg_rad_s", Vector(e.bg))
      .Set("ba_m_s2", Vector(e.ba));
  return json;
}

vio::io::Json TruthJson(const vio::sim::CameraTruth& truth) {
  vio::io::Json json = vio::io::Json::Object();
  json.Set("source", truth.source)
      .Set("td_ms", truth.td * 1e3)
      .Set("q_b_c_xyzw", QuaternionXyzw(truth.T_b_c.q()))
      .Set("p_b_c_m", Vector(truth.T_b_c.p()));
  return json;
}

vio::io::Json CalibrationErrorJson(const Segment& segment, const vio::sim::CameraTruth& truth) {
  const vio::CameraEstimate& e = segment.newest.camera0();
  vio::io::Json json = vio::io::Json::Object();
  json.Set("rotation_deg", vio::so3::AngularDistance(e.T_b_c.q(), truth.T_b_c.q()) * 180.0 / M_PI)
      .Set("translation_m", (e.T_b_c.p() - truth.T_b_c.p()).norm())
      .Set("td_ms", (e.td - truth.td) * 1e3)
      .Set("td_abs_ms", std::abs(e.td - truth.td) * 1e3)
      .Set("td_within_1ms_after_s", OptionalNumber(TdConvergedAfter(segment, truth.td)));
  return json;
}

/// Image stamps missing from camera 0's stream: each interval longer than 1.5 median periods
/// holds round(interval / period) - 1 frames that never came (dropped, or listed without a file).
int DroppedFrames(const std::vector<vio::io::ImageRecord>& images) {
  if (images.size() < 3) return 0;
  std::vector<double> steps;
  for (size_t i = 1; i < images.size(); ++i) steps.push_back(static_cast<double>(images[i].t_ns - images[i - 1].t_ns));
  const double period = vio::Percentile(steps, 0.5);
  int dropped = 0;
  for (double step : steps) {
    if (step > 1.5 * period) dropped += static_cast<int>(std::lround(step / period)) - 1;
  }
  return dropped;
}

/// Every input problem, counted by kind.
vio::io::Json FaultsJson(const vio::io::EurocDataset& dataset, const vio::io::PlaybackStats& played,
                         const vio::PipelineStats& stats, const RunRecorder& recorder) {
  vio::io::Json read = vio::io::Json::Object();
  for (const auto& [key, count] : dataset.report().counts) read.Set(key, count);
  vio::io::Json imu = vio::io::Json::Object();
  imu.Set("rejected", stats.imu_rejected)
      .Set("rejected_non_finite", stats.imu_rejected_non_finite)
      .Set("rejected_out_of_order", stats.imu_rejected_out_of_order)
      .Set("rejected_saturated", stats.imu_rejected_saturated)
      .Set("gaps", stats.imu_gaps)
      .Set("gaps_bridged", stats.imu_gaps_bridged)
      .Set("longest_gap_s", stats.longest_imu_gap_s);
  vio::io::Json rejected_json = vio::io::Json::Object();
  for (const auto& [kind, count] : recorder.rejected_by_stage()) rejected_json.Set(kind, count);
  vio::io::Json frames = vio::io::Json::Object();
  frames
      .Set("images_listed_missing",
           dataset.report().counts.count("cam0/image_missing") ? dataset.report().counts.at("cam0/image_missing") : 0)
      .Set("images_unreadable", played.images_unreadable)
      .Set("dropped", DroppedFrames(dataset.images(0)))
      .Set("refused", played.frames_refused)
      .Set("without_features", recorder.frames_without_features())
      .Set("rejected_by_stage", std::move(rejected_json));
  // Per camera, by name: a camera that went silent or sent stamps backwards.
  vio::io::Json cameras = vio::io::Json::Object();
  for (size_t k = 0; k < stats.cameras.size(); ++k) {
    const vio::CameraStats& c = stats.cameras[k];
    vio::io::Json camera = vio::io::Json::Object();
    camera.Set("frames_received", c.frames_received)
        .Set("frames_out_of_order", c.frames_out_of_order)
        .Set("silences", c.silences)
        .Set("silent_at_end", c.silent)
        .Set("longest_silence_s", c.longest_silence_s);
    cameras.Set(dataset.calibration().cameras[k].name, std::move(camera));
  }
  vio::io::Json json = vio::io::Json::Object();
  json.Set("rows_skipped_by_reason", std::move(read))
      .Set("imu", std::move(imu))
      .Set("frames", std::move(frames))
      .Set("cameras", std::move(cameras))
      .Set("resets", stats.resets)
      .Set("world_frame_continuations", stats.world_frame_continuations);
  return json;
}

vio::io::Trajectory GroundTruthPoses(const vio::io::EurocDataset& dataset) {
  vio::io::Trajectory groundtruth;
  for (const vio::io::GroundTruthRecord& g : dataset.groundtruth()) {
    groundtruth.push_back({g.t_ns, vio::Pose(g.q_w_b, g.p_w_b)});
  }
  return groundtruth;
}

/// ATE/RPE of the whole written trajectory under one alignment.
vio::io::Json WholeRunEvaluation(const vio::io::EurocDataset& dataset, const vio::io::Trajectory& trajectory) {
  const StatusOr<vio::eval::EvaluationResult> result =
      vio::eval::EvaluateTrajectory(GroundTruthPoses(dataset), trajectory, vio::eval::EvaluationOptions());
  if (result.ok()) return vio::eval::ToJson(*result);
  vio::io::Json error = vio::io::Json::Object();
  error.Set("error", result.status().message());
  return error;
}

Status Run() {
  if (FLAGS_dataset.empty() || FLAGS_out.empty()) return Status::Error("--dataset and --out are required");
  if (!std::isfinite(FLAGS_time_shift_ms)) return Status::Error("--time_shift_ms must be finite");
  if (!(FLAGS_max_seconds >= 0.0)) return Status::Error("--max_seconds must be >= 0");
  if (!(FLAGS_progress_every_s > 0.0)) return Status::Error("--progress_every_s must be > 0");
  if (FLAGS_prefetch_images < 0) return Status::Error("--prefetch_images must be >= 0");
  if (FLAGS_pipeline_threads != 1 && FLAGS_pipeline_threads != 2) return Status::Error("--pipeline_threads: 1 or 2");
  if (FLAGS_frontend_prediction_lag < -1 || FLAGS_frontend_prediction_lag > vio::kMaxFrontendPredictionLag) {
    return Status::Error("--frontend_prediction_lag: 0 to " + std::to_string(vio::kMaxFrontendPredictionLag) +
                         ", or -1 (the config's)");
  }
  if (!std::isfinite(FLAGS_max_solver_time_s) || (FLAGS_max_solver_time_s < 0.0 && FLAGS_max_solver_time_s != -1.0)) {
    return Status::Error("--max_solver_time_s: >= 0, or -1 (the config's)");
  }
  if (FLAGS_max_queued_images < 0) return Status::Error("--max_queued_images must be >= 0");
  if (FLAGS_max_queued_imu < 1) return Status::Error("--max_queued_imu must be >= 1");
  if (!(FLAGS_replay_rate >= 0.0)) return Status::Error("--replay_rate must be >= 0");
  cv::setNumThreads(FLAGS_opencv_threads);

  StatusOr<vio::PipelineOptions> options = vio::io::LoadPipelineOptions(FLAGS_config);
  if (!options.ok()) return options.status();
  if (!FLAGS_backend.empty()) {
    StatusOr<vio::EstimatorKind> kind = vio::EstimatorKindFromString(FLAGS_backend);
    if (!kind.ok()) return Status::Error("--backend: " + kind.status().message());
    options->estimator = *kind;
  }
  if (FLAGS_frontend_prediction_lag >= 0) options->staging.frontend_prediction_lag = FLAGS_frontend_prediction_lag;
  if (FLAGS_max_solver_time_s >= 0.0) options->backend.estimator.max_solver_time_s = FLAGS_max_solver_time_s;
  if (FLAGS_pipeline_threads == 2 && options->staging.frontend_prediction_lag < 1) {
    if (FLAGS_frontend_prediction_lag == 0)
      return Status::Error("--pipeline_threads 2 needs frontend_prediction_lag >= 1");
    LOG(INFO) << "--pipeline_threads 2: staging.frontend_prediction_lag " << kTwoThreadLag;
    options->staging.frontend_prediction_lag = kTwoThreadLag;
  }
  StatusOr<std::vector<int>> cameras = ParseCameraList(FLAGS_cameras);
  if (!cameras.ok()) return Status::Error("--cameras: " + cameras.status().message());
  vio::io::EurocOpenOptions open_options;
  open_options.mode = vio::io::ReadMode::kLenient;
  open_options.cameras = *cameras;
  StatusOr<vio::io::EurocDataset> dataset = vio::io::EurocDataset::Open(FLAGS_dataset, open_options);
  if (!dataset.ok()) return dataset.status();
  for (const std::string& problem : dataset->report().problems) LOG(WARNING) << "dataset: " << problem;
  if (dataset->imu().empty()) return Status::Error(FLAGS_dataset + ": no IMU");
  std::vector<std::string> camera_names;
  for (int k = 0; k < dataset->num_cameras(); ++k) {
    camera_names.push_back(dataset->calibration().cameras[k].name);
    if (dataset->images(k).empty()) return Status::Error(FLAGS_dataset + ": no " + camera_names.back() + " images");
  }

  const double shift_s = FLAGS_time_shift_ms * 1e-3;
  StatusOr<vio::sim::CameraTruth> truth = ReadTruth(*dataset, FLAGS_dataset, shift_s);
  if (!truth.ok()) return truth.status();

  vio::PipelineSensors sensors;
  sensors.cameras = dataset->calibration().cameras;
  sensors.imu_noise = dataset->calibration().imu.noise;
  std::optional<vio::VioPipeline> pipeline;
  std::unique_ptr<vio::Runtime> runtime;
  const int max_queued_images =
      FLAGS_max_queued_images > 0 ? FLAGS_max_queued_images : options->staging.frontend_prediction_lag + 2;
  if (FLAGS_pipeline_threads == 1) {
    StatusOr<vio::VioPipeline> created = vio::VioPipeline::Create(*options, sensors);
    if (!created.ok()) return created.status();
    pipeline.emplace(std::move(created).value());
  } else {
    vio::RuntimeOptions runtime_options;
    runtime_options.pipeline_threads = 2;
    runtime_options.max_queued_images = max_queued_images;
    runtime_options.max_queued_imu = FLAGS_max_queued_imu;  // the replay waits for room
    StatusOr<std::unique_ptr<vio::Runtime>> created = vio::Runtime::Create(*options, sensors, runtime_options);
    if (!created.ok()) return created.status();
    runtime = std::move(created).value();
  }

  std::error_code ec;
  fs::create_directories(FLAGS_out, ec);
  if (ec) return Status::Error(FLAGS_out + ": cannot create the output folder: " + ec.message());

  vio::io::DatasetPlayerOptions play_options;
  play_options.time_shift_s = shift_s;
  play_options.max_seconds = FLAGS_max_seconds;
  play_options.prefetch_images = FLAGS_prefetch_images;
  StatusOr<vio::io::DatasetPlayer> player = vio::io::DatasetPlayer::Create(*dataset, play_options);
  if (!player.ok()) return player.status();
  const vio::TimestampNs origin_ns = player->origin_ns();

  const Clock::time_point start = Clock::now();
  StatusOr<RunRecorder> recorder =
      RunRecorder::Create(FLAGS_out, camera_names, origin_ns, start, FLAGS_progress_every_s);
  if (!recorder.ok()) return recorder.status();
  LatencyMeter latency;
  StatusOr<vio::io::PlaybackStats> played = Status::Error("not played");
  vio::PipelineStats stats;
  if (pipeline) {
    PipelineConsumer consumer(&*pipeline, &*recorder, &latency);
    played = player->Play(&consumer);
    if (!played.ok()) return played.status();
    pipeline->Flush();
    consumer.AfterMeasurement();
    stats = pipeline->stats();
  } else {
    RuntimeConsumer consumer(&*recorder, &latency);
    if (Status s = consumer.Attach(runtime.get(), max_queued_images); !s.ok()) return s;
    if (Status s = runtime->Start(); !s.ok()) return s;
    played = player->Play(&consumer);
    runtime->Stop();
    if (!played.ok()) return played.status();
    consumer.AfterMeasurement();
    stats = runtime->pipeline_stats();
  }
  const double wall_s = vio::run::WallSecondsSince(start);

  // Files.
  if (Status s = recorder->Finish(); !s.ok()) return s;
  const std::vector<Segment>& segments = recorder->segments();
  const fs::path out_dir(FLAGS_out);

  // Summary.
  const double data_s = recorder->first_t() ? recorder->last_t() - *recorder->first_t() : 0.0;
  vio::io::Json init = vio::io::Json::Object();
  init.Set("initialized", recorder->init_t_cam().has_value());
  if (recorder->init_t_cam()) {
    init.Set("data_time_s", *recorder->init_t_cam() - *recorder->first_t())
        .Set("wall_time_s", OptionalNumber(recorder->init_wall_s()));
  } else {
    init.Set("last_reason", recorder->last_init_reason()).Set("last_message", recorder->last_init_message());
    vio::io::Json reasons = vio::io::Json::Object();
    for (const auto& [reason, frames] : recorder->init_reason_frames()) reasons.Set(reason, frames);
    init.Set("frames_by_reason", std::move(reasons));
  }
  const double pipeline_s = recorder->pipeline_s();
  vio::io::Json speed = StageTimes(recorder->stage_samples());
  speed.Set("data_s", data_s)
      .Set("wall_s", wall_s)
      .Set("x_real_time", wall_s > 0.0 ? data_s / wall_s : NAN)
      .Set("prefetch_images", FLAGS_prefetch_images)
      .Set("image_read_ms_mean", played->images_read > 0 ? 1e3 * played->image_read_s / played->images_read : NAN)
      .Set("pipeline_s", pipeline_s)
      .Set("x_real_time_pipeline", pipeline_s > 0.0 ? data_s / pipeline_s : NAN)
      .Set("pipeline_threads", FLAGS_pipeline_threads)
      .Set("frontend_prediction_lag", options->staging.frontend_prediction_lag)
      .Set("frames_per_s", wall_s > 0.0 ? static_cast<double>(stats.frames_received) / wall_s : NAN)
      .Set("image_to_pose_ms_median", vio::Percentile(latency.ms(), 0.5))
      .Set("image_to_pose_ms_p99", vio::Percentile(latency.ms(), 0.99))
      .Set("image_to_pose_frames", static_cast<int>(latency.ms().size()))
      .Set("replay_rate", FLAGS_replay_rate);

  std::vector<double> peak_by_minute, rss_by_minute, recorder_by_minute, frame_ms_by_minute, frame_cpu_ms_by_minute;
  for (const vio::run::MinuteStats& m : recorder->minutes()) {
    peak_by_minute.push_back(m.peak_rss_mb);
    rss_by_minute.push_back(m.rss_mb);
    recorder_by_minute.push_back(m.recorder_mb);
    frame_ms_by_minute.push_back(m.frame_ms_mean);
    frame_cpu_ms_by_minute.push_back(m.frame_cpu_ms_mean);
  }
  vio::io::Json memory = vio::io::Json::Object();
  memory.Set("peak_rss_mb", vio::io::PeakRssMb())
      .Set("peak_rss_mb_by_data_minute", vio::io::Json::Array(peak_by_minute))
      .Set("rss_mb_by_data_minute", vio::io::Json::Array(rss_by_minute))
      .Set("recorder_mb_by_data_minute", vio::io::Json::Array(recorder_by_minute));
  speed.Set("frame_ms_mean_by_data_minute", vio::io::Json::Array(frame_ms_by_minute))
      .Set("frame_cpu_ms_mean_by_data_minute", vio::io::Json::Array(frame_cpu_ms_by_minute));

  vio::io::Json summary = vio::io::Json::Object();
  summary.Set("dataset", FLAGS_dataset)
      .Set("estimator", vio::ToString(options->estimator))
      .Set("cameras", CameraNamesJson(camera_names))
      .Set("config", FLAGS_config.empty() ? vio::io::Json() : vio::io::Json(FLAGS_config))
      .Set("time_shift_ms", FLAGS_time_shift_ms)
      .Set("frames", stats.frames_received)
      .Set("frames_tracked", recorder->frames_tracked())
      .Set("frames_rejected", stats.frames_rejected)
      .Set("images_unreadable", played->images_unreadable)
      .Set("frames_refused", played->frames_refused)
      .Set("imu_refused", played->imu_refused)
      .Set("dataset_problems", static_cast<int>(dataset->report().problems.size()))
      .Set("init", std::move(init))
      .Set("initializations", stats.initializations)
      .Set("resets", stats.resets)
      .Set("initializer_restarts", stats.initializer_restarts)
      .Set("segments", static_cast<int>(segments.size()))
      .Set("faults", FaultsJson(*dataset, *played, stats, *recorder))
      .Set("speed", std::move(speed))
      .Set("memory", std::move(memory))
      .Set("truth", TruthJson(*truth));

  // Calibration: the newest estimate, i.e. the end of the last segment.
  summary.Set("final", segments.empty() ? vio::io::Json() : CalibrationJson(segments.back().newest));
  summary.Set("calibration_error", segments.empty() ? vio::io::Json() : CalibrationErrorJson(segments.back(), *truth));

  const Segment* longest = LongestSegment(segments);

  vio::io::Json evaluation;
  if (!dataset->groundtruth().empty() && longest != nullptr) {
    const StatusOr<vio::eval::EvaluationResult> result =
        vio::eval::EvaluateTrajectory(GroundTruthPoses(*dataset), longest->poses, vio::eval::EvaluationOptions());
    if (result.ok()) {
      evaluation = vio::eval::ToJson(*result);
      evaluation.Set("segment_poses", static_cast<int>(longest->poses.size()));
      if (Status s = vio::io::WriteTum((out_dir / "trajectory_aligned.tum").string(), result->aligned_estimate);
          !s.ok()) {
        return s;
      }
      std::printf("%s", vio::eval::FormatReport(*result).c_str());
    } else {
      LOG(WARNING) << "evaluation: " << result.status().message();
      evaluation = vio::io::Json::Object();
      evaluation.Set("error", result.status().message());
    }
  }
  summary.Set("evaluation", std::move(evaluation));
  const vio::io::Trajectory trajectory = vio::run::WholeTrajectory(segments);
  summary.Set("evaluation_whole_run", dataset->groundtruth().empty() || trajectory.empty()
                                          ? vio::io::Json()
                                          : WholeRunEvaluation(*dataset, trajectory));
  if (Status s = vio::io::WriteJsonFile((out_dir / "summary.json").string(), summary); !s.ok()) return s;
  std::printf("%s\n", summary.Dump().c_str());
  return Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage(
      "vio_run --dataset DIR --out DIR [--config FILE] [--backend window|msckf] [--cameras cam0,...] "
      "[--time_shift_ms X] [--max_seconds S]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  const Status status = Run();
  if (!status.ok()) {
    LOG(ERROR) << status.message();
    return 1;
  }
  return 0;
}
