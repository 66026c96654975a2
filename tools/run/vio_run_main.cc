// vio_run: the whole monocular pipeline (frontend, initializer, sliding-window estimator) on an
// EuRoC ASL sequence.
//
//   vio_run --dataset DIR --out DIR [--config FILE] [--time_shift_ms X] [--max_seconds S]
//           [--prefetch_images N]
//
// Images are decoded N ahead on a worker thread (default 4), as a camera driver would hand them
// over decoded; --prefetch_images 0 decodes them on the pipeline's thread (the one-core figure).
// Uses cam0 and imu0. --time_shift_ms adds X ms to every camera stamp on the fly, which changes
// the true td by -X ms (vio/core/time.h). Missing or unreadable images are reported and skipped.
// Writes into --out:
//   trajectory.tum, trajectory.csv   T_w_b at the IMU time of each frame's state (t_cam + td); the
//                                    CSV has EuRoC's 17 groundtruth columns (p, q wxyz, v, bg, ba)
//   trajectory_aligned.tum           the same, SE(3)-aligned to the groundtruth (when present)
//   calibration.csv                  t, td_ms, q_b_c (xyzw), p_b_c per tracked frame
//   timing.csv                       per frame: stage and wall-clock ms of each stage, and the
//                                    pipeline thread's processor time for the frame (cpu_ms)
//   summary.json                     init time, resets, final calibration, speed (x real time of the
//                                    whole run, and of the pipeline alone without image decoding;
//                                    image_read_ms_mean: the pipeline thread's wait for each image),
//                                    memory (peak, and per minute of data: peak and current RSS,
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
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/core.hpp>

#include "vio/backend/pipeline.h"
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
#include "vio/sim/output.h"

DEFINE_string(dataset, "", "EuRoC ASL folder (holding mav0/ or mav0 itself)");
DEFINE_string(out, "", "Output folder (created)");
DEFINE_string(config, "", "Pipeline YAML (configs/euroc_mono.yaml layout); code defaults when empty");
DEFINE_double(time_shift_ms, 0.0, "Added to every camera stamp (ms); the true td changes by minus this");
DEFINE_double(max_seconds, 0.0, "Stop after this much camera data (s); 0 = the whole sequence");
DEFINE_double(progress_every_s, 5.0, "Log a progress line every this many seconds of data");
DEFINE_int32(opencv_threads, 1, "OpenCV worker threads (1 = the single-core figure)");
DEFINE_int32(prefetch_images, 4,
             "Images decoded ahead on a worker thread (0 = decode on the pipeline's thread: the single-core figure)");

namespace {

namespace fs = std::filesystem;
using vio::Status;
using vio::StatusOr;
using Clock = std::chrono::steady_clock;

/// |td error| below which the time offset counts as converged (ms), as in the target.
constexpr double kTdConvergedMs = 1.0;

/// One frame of the run, as written to timing.csv.
struct FrameRow {
  vio::TimestampNs t_cam_ns = 0;
  vio::PipelineFrameOutput output;
  double cpu_ms = 0.0;  ///< the pipeline thread's processor time for the frame
};

/// Per minute of camera data: memory and per-frame time (wall and processor).
struct MinuteStats {
  double peak_rss_mb = 0.0;
  double rss_mb = 0.0;
  int frames = 0;
  double frame_ms_mean = 0.0;
  double frame_cpu_ms_mean = 0.0;
};

/// A stretch of tracking between two (re-)initializations; its poses share one world frame.
struct Segment {
  vio::io::Trajectory poses;
  std::vector<vio::io::VelocityAndBiases> states;
  std::vector<vio::EstimatorFrameOutput> outputs;
};

double WallSeconds(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// The true calibration of camera 0 with the applied camera-stamp shift (s) taken into td.
StatusOr<vio::sim::CameraTruth> ReadTruth(const vio::io::EurocDataset& dataset, const std::string& root,
                                          double shift_s) {
  StatusOr<vio::sim::CameraTruth> truth = vio::sim::LookupCameraTruth(root, dataset.calibration().cameras[0]);
  if (truth.ok()) (*truth).td -= shift_s;
  return truth;
}

vio::io::Json Vector(const Eigen::Vector3d& v) { return vio::io::Json::Array({v.x(), v.y(), v.z()}); }
vio::io::Json QuaternionXyzw(const Eigen::Quaterniond& q) { return vio::io::Json::Array({q.x(), q.y(), q.z(), q.w()}); }

Status WriteCalibrationCsv(const std::string& path, const std::vector<Segment>& segments, vio::TimestampNs origin_ns) {
  std::ofstream out(path);
  if (!out) return Status::Error(path + ": cannot open for writing");
  out << "#t[s],segment,td_ms,qx,qy,qz,qw,px,py,pz\n";
  out.precision(10);
  for (size_t s = 0; s < segments.size(); ++s) {
    for (const vio::EstimatorFrameOutput& e : segments[s].outputs) {
      const Eigen::Quaterniond& q = e.T_b_c.q();
      const Eigen::Vector3d& p = e.T_b_c.p();
      out << vio::io::FormatNsAsSeconds(origin_ns + vio::SecondsToNs(e.t_imu)) << ',' << s << ',' << e.td * 1e3 << ','
          << q.x() << ',' << q.y() << ',' << q.z() << ',' << q.w() << ',' << p.x() << ',' << p.y() << ',' << p.z()
          << '\n';
    }
  }
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

Status WriteTimingCsv(const std::string& path, const std::vector<FrameRow>& rows) {
  std::ofstream out(path);
  if (!out) return Status::Error(path + ": cannot open for writing");
  out << "#t_cam_ns,stage,features,frontend_ms,initializer_ms,estimator_ms,solve_ms,marginalization_ms,total_ms,"
         "cpu_ms\n";
  for (const FrameRow& r : rows) {
    const vio::PipelineFrameOutput& o = r.output;
    const bool solved = o.stage == vio::PipelineStage::kTracking && o.estimate;
    out << r.t_cam_ns << ',' << vio::ToString(o.stage) << ',' << o.num_features << ',' << o.times.frontend_ms << ','
        << o.times.initializer_ms << ',' << o.times.estimator_ms << ',' << (solved ? o.estimate->solve_ms : 0.0) << ','
        << (solved ? o.estimate->marginalization_ms : 0.0) << ',' << o.times.total_ms << ',' << r.cpu_ms << '\n';
  }
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

/// Collects the pipeline's outputs into rows and tracking segments, and logs progress.
class RunRecorder {
 public:
  RunRecorder(vio::TimestampNs origin_ns, Clock::time_point start) : origin_ns_(origin_ns), start_(start) {}

  void Add(const vio::PipelineFrameOutput& o, double cpu_ms) {
    rows_.push_back({origin_ns_ + vio::SecondsToNs(o.t_cam), o, cpu_ms});
    if (!first_t_) first_t_ = o.t_cam;
    last_t_ = o.t_cam;
    if (o.stage == vio::PipelineStage::kInitializing && o.init_status != vio::InitStatus::kSucceeded) {
      // A sequence that ends at rest would otherwise hide why the moving part did not initialize.
      const bool still = o.init_status == vio::InitStatus::kStaticWaitingForMotion;
      if (!still || last_init_message_.empty()) {
        last_init_reason_ = vio::ToString(o.init_reason);
        last_init_message_ = o.message;
      }
      ++init_reason_frames_[still ? "static_waiting_for_motion" : vio::ToString(o.init_reason)];
    }
    if (o.estimate) AddEstimate(o);
    if (o.stage == vio::PipelineStage::kReset) in_segment_ = false;
    ++frames_since_progress_;
    if (o.t_cam >= next_progress_t_) LogProgress(o);
    minute_wall_ms_ += o.times.total_ms;
    minute_cpu_ms_ += cpu_ms;
    ++minute_frames_;
    while (o.t_cam - *first_t_ >= 60.0 * (minutes_.size() + 1)) {
      MinuteStats m;
      m.peak_rss_mb = vio::io::PeakRssMb();
      m.rss_mb = vio::io::CurrentRssMb();
      m.frames = minute_frames_;
      m.frame_ms_mean = minute_frames_ > 0 ? minute_wall_ms_ / minute_frames_ : NAN;
      m.frame_cpu_ms_mean = minute_frames_ > 0 ? minute_cpu_ms_ / minute_frames_ : NAN;
      minutes_.push_back(m);
      minute_wall_ms_ = minute_cpu_ms_ = 0.0;
      minute_frames_ = 0;
    }
  }

  const std::vector<FrameRow>& rows() const { return rows_; }
  const std::vector<Segment>& segments() const { return segments_; }
  std::optional<double> first_t() const { return first_t_; }
  double last_t() const { return last_t_; }
  std::optional<double> init_t_cam() const { return init_t_cam_; }
  std::optional<double> init_wall_s() const { return init_wall_s_; }
  const std::string& last_init_reason() const { return last_init_reason_; }
  const std::string& last_init_message() const { return last_init_message_; }
  /// Memory and frame times of each whole minute of camera data.
  const std::vector<MinuteStats>& minutes() const { return minutes_; }
  /// Frames spent initializing, by the initializer's reason after each ("none": no attempt failed).
  const std::map<std::string, int>& init_reason_frames() const { return init_reason_frames_; }

 private:
  void AddEstimate(const vio::PipelineFrameOutput& o) {
    const vio::EstimatorFrameOutput& e = *o.estimate;
    if (!in_segment_) {
      segments_.emplace_back();
      in_segment_ = true;
      if (!init_t_cam_) {
        init_t_cam_ = o.t_cam;
        init_wall_s_ = WallSeconds(start_);
      }
    }
    Segment& segment = segments_.back();
    const vio::TimestampNs t_ns = origin_ns_ + vio::SecondsToNs(e.t_imu);
    // The state time moves with the td estimate; a jump back past the previous state would break
    // the trajectory's order, so such a (rare) pose is reported and left out.
    if (!segment.poses.empty() && t_ns <= segment.poses.back().t_ns) {
      LOG(WARNING) << "state at t_imu = " << vio::io::FormatNsAsSeconds(t_ns)
                   << " s is not after the previous one; left out of the trajectory";
      return;
    }
    segment.poses.push_back({t_ns, e.T_w_b});
    segment.states.push_back({e.v_w_b, e.bg, e.ba});
    segment.outputs.push_back(e);
  }

  void LogProgress(const vio::PipelineFrameOutput& o) {
    const double wall = WallSeconds(start_);
    const double fps = frames_since_progress_ / std::max(1e-9, wall - last_progress_wall_);
    const double data_s = o.t_cam - *first_t_;
    std::string state = vio::ToString(o.stage);
    if (o.stage == vio::PipelineStage::kInitializing) state += " (" + vio::ToString(o.init_status) + ")";
    const double rss = vio::io::PeakRssMb();
    char line[320];
    if (o.estimate) {
      std::snprintf(line, sizeof(line),
                    "t = %7.2f s  %-12s td = %7.2f ms  features %3d  %6.1f fps  x%.1f real time  peak RSS %.0f MiB",
                    data_s, state.c_str(), o.estimate->td * 1e3, o.num_features, fps, data_s / std::max(1e-9, wall),
                    rss);
    } else {
      std::snprintf(line, sizeof(line),
                    "t = %7.2f s  %-12s %s  features %3d  %6.1f fps  x%.1f real time  peak RSS %.0f MiB", data_s,
                    state.c_str(), o.message.c_str(), o.num_features, fps, data_s / std::max(1e-9, wall), rss);
    }
    LOG(INFO) << line;
    next_progress_t_ = o.t_cam + FLAGS_progress_every_s;
    frames_since_progress_ = 0;
    last_progress_wall_ = wall;
  }

  vio::TimestampNs origin_ns_;
  Clock::time_point start_;
  std::vector<FrameRow> rows_;
  std::vector<Segment> segments_;
  bool in_segment_ = false;
  std::optional<double> first_t_;
  double last_t_ = 0.0;
  std::optional<double> init_t_cam_;
  std::optional<double> init_wall_s_;
  std::string last_init_reason_ = "none";
  std::string last_init_message_;
  std::map<std::string, int> init_reason_frames_;
  std::vector<MinuteStats> minutes_;
  double minute_wall_ms_ = 0.0;
  double minute_cpu_ms_ = 0.0;
  int minute_frames_ = 0;
  double next_progress_t_ = -1e300;
  int frames_since_progress_ = 0;
  double last_progress_wall_ = 0.0;
};

/// The pipeline as the dataset player's consumer; its outputs go to the recorder as they come,
/// each with the processor time its thread spent in the pipeline since the previous outputs
/// (shared evenly when one measurement released several frames).
class PipelineConsumer : public vio::io::PlaybackConsumer {
 public:
  PipelineConsumer(vio::VioPipeline* pipeline, RunRecorder* recorder) : pipeline_(pipeline), recorder_(recorder) {}
  Status AddImu(const vio::ImuSample& sample) override {
    return Timed([&] { return pipeline_->AddImu(sample); });
  }
  Status AddImage(double t_cam, const cv::Mat& image) override {
    return Timed([&] { return pipeline_->AddImage(t_cam, image); });
  }
  void Flush() {
    Timed([&] {
      pipeline_->Flush();
      return Status::Ok();
    });
    AfterMeasurement();
  }
  void AfterMeasurement() override {
    const std::vector<vio::PipelineFrameOutput> outputs = pipeline_->TakeOutputs();
    if (outputs.empty()) return;
    for (const vio::PipelineFrameOutput& o : outputs) recorder_->Add(o, cpu_ms_ / outputs.size());
    cpu_ms_ = 0.0;
  }

 private:
  template <typename Call>
  Status Timed(Call call) {
    const double start = vio::io::ThreadCpuMs();
    Status s = call();
    cpu_ms_ += vio::io::ThreadCpuMs() - start;
    return s;
  }

  vio::VioPipeline* pipeline_;
  RunRecorder* recorder_;
  double cpu_ms_ = 0.0;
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
  for (const vio::EstimatorFrameOutput& e : segment.outputs) {
    if (std::abs(e.td - true_td) * 1e3 < kTdConvergedMs) {
      if (!since) since = e.t_cam - segment.outputs.front().t_cam;
    } else {
      since.reset();
    }
  }
  return since;
}

vio::io::Json OptionalNumber(const std::optional<double>& v) { return v ? vio::io::Json(*v) : vio::io::Json(); }

vio::io::Json StageTimes(const std::vector<FrameRow>& rows) {
  std::vector<double> total, frontend, estimator, solve, marginalization, initializer;
  for (const FrameRow& r : rows) {
    const vio::PipelineFrameOutput& o = r.output;
    if (o.stage == vio::PipelineStage::kRejected) continue;
    total.push_back(o.times.total_ms);
    frontend.push_back(o.times.frontend_ms);
    if (o.stage == vio::PipelineStage::kTracking && o.estimate) {
      estimator.push_back(o.times.estimator_ms);
      solve.push_back(o.estimate->solve_ms);
      marginalization.push_back(o.estimate->marginalization_ms);
    } else {
      initializer.push_back(o.times.initializer_ms);
    }
  }
  vio::io::Json json = vio::io::Json::Object();
  json.Set("frame_total_ms_median", vio::Percentile(total, 0.5))
      .Set("frame_total_ms_p99", vio::Percentile(total, 0.99))
      .Set("frontend_ms_median", vio::Percentile(frontend, 0.5))
      .Set("initializer_ms_median", vio::Percentile(initializer, 0.5))
      .Set("initializer_ms_p99", vio::Percentile(initializer, 0.99))
      .Set("estimator_ms_median", vio::Percentile(estimator, 0.5))
      .Set("estimator_ms_p99", vio::Percentile(estimator, 0.99))
      .Set("solve_ms_median", vio::Percentile(solve, 0.5))
      .Set("solve_ms_p99", vio::Percentile(solve, 0.99))
      .Set("marginalization_ms_median", vio::Percentile(marginalization, 0.5));
  return json;
}

vio::io::Json CalibrationJson(const vio::EstimatorFrameOutput& e) {
  vio::io::Json json = vio::io::Json::Object();
  json.Set("td_ms", e.td * 1e3)
      .Set("q_b_c_xyzw", QuaternionXyzw(e.T_b_c.q()))
      .Set("p_b_c_m", Vector(e.T_b_c.p()))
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
  const vio::EstimatorFrameOutput& e = segment.outputs.back();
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

/// What a rejected frame's message says first: the stage that refused it ("frontend", "estimator", ...).
std::string RejectionKind(const std::string& message) {
  const size_t colon = message.find(':');
  return colon == std::string::npos ? message.substr(0, 40) : message.substr(0, colon);
}

/// Every input problem, counted by kind.
vio::io::Json FaultsJson(const vio::io::EurocDataset& dataset, const vio::io::PlaybackStats& played,
                         const vio::PipelineStats& stats, const std::vector<FrameRow>& rows) {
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
  int without_features = 0;
  std::map<std::string, int> rejected;
  for (const FrameRow& r : rows) {
    if (r.output.stage == vio::PipelineStage::kRejected) ++rejected[RejectionKind(r.output.message)];
    if (r.output.stage != vio::PipelineStage::kRejected && r.output.num_features == 0) ++without_features;
  }
  vio::io::Json rejected_json = vio::io::Json::Object();
  for (const auto& [kind, count] : rejected) rejected_json.Set(kind, count);
  vio::io::Json frames = vio::io::Json::Object();
  frames
      .Set("images_listed_missing",
           dataset.report().counts.count("cam0/image_missing") ? dataset.report().counts.at("cam0/image_missing") : 0)
      .Set("images_unreadable", played.images_unreadable)
      .Set("dropped", DroppedFrames(dataset.images(0)))
      .Set("refused", played.frames_refused)
      .Set("without_features", without_features)
      .Set("rejected_by_stage", std::move(rejected_json));
  vio::io::Json json = vio::io::Json::Object();
  json.Set("rows_skipped_by_reason", std::move(read))
      .Set("imu", std::move(imu))
      .Set("frames", std::move(frames))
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
  cv::setNumThreads(FLAGS_opencv_threads);

  StatusOr<vio::PipelineOptions> options = vio::io::LoadPipelineOptions(FLAGS_config);
  if (!options.ok()) return options.status();
  vio::io::EurocOpenOptions open_options;
  open_options.mode = vio::io::ReadMode::kLenient;
  open_options.cameras = {0};
  StatusOr<vio::io::EurocDataset> dataset = vio::io::EurocDataset::Open(FLAGS_dataset, open_options);
  if (!dataset.ok()) return dataset.status();
  for (const std::string& problem : dataset->report().problems) LOG(WARNING) << "dataset: " << problem;
  if (dataset->imu().empty() || dataset->images(0).empty())
    return Status::Error(FLAGS_dataset + ": no IMU or no cam0 images");

  const double shift_s = FLAGS_time_shift_ms * 1e-3;
  StatusOr<vio::sim::CameraTruth> truth = ReadTruth(*dataset, FLAGS_dataset, shift_s);
  if (!truth.ok()) return truth.status();

  vio::PipelineSensors sensors;
  sensors.cameras = {dataset->calibration().cameras[0]};
  sensors.imu_noise = dataset->calibration().imu.noise;
  StatusOr<vio::VioPipeline> pipeline = vio::VioPipeline::Create(*options, sensors);
  if (!pipeline.ok()) return pipeline.status();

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
  RunRecorder recorder(origin_ns, start);
  PipelineConsumer consumer(&*pipeline, &recorder);
  const StatusOr<vio::io::PlaybackStats> played = player->Play(&consumer);
  if (!played.ok()) return played.status();
  consumer.Flush();
  const double wall_s = WallSeconds(start);

  // Files.
  const std::vector<Segment>& segments = recorder.segments();
  vio::io::Trajectory trajectory;
  std::vector<vio::io::VelocityAndBiases> states;
  for (const Segment& s : segments) {
    for (size_t i = 0; i < s.poses.size(); ++i) {
      if (!trajectory.empty() && s.poses[i].t_ns <= trajectory.back().t_ns) continue;
      trajectory.push_back(s.poses[i]);
      states.push_back(s.states[i]);
    }
  }
  const fs::path out_dir(FLAGS_out);
  if (Status s = vio::io::WriteTum((out_dir / "trajectory.tum").string(), trajectory); !s.ok()) return s;
  if (Status s = vio::io::WriteEurocCsv((out_dir / "trajectory.csv").string(), trajectory, states); !s.ok()) return s;
  if (Status s = WriteCalibrationCsv((out_dir / "calibration.csv").string(), segments, origin_ns); !s.ok()) return s;
  if (Status s = WriteTimingCsv((out_dir / "timing.csv").string(), recorder.rows()); !s.ok()) return s;

  // Summary.
  const vio::PipelineStats& stats = pipeline->stats();
  const double data_s = recorder.first_t() ? recorder.last_t() - *recorder.first_t() : 0.0;
  int frames_tracked = 0;
  for (const FrameRow& r : recorder.rows()) frames_tracked += r.output.stage == vio::PipelineStage::kTracking ? 1 : 0;
  vio::io::Json init = vio::io::Json::Object();
  init.Set("initialized", recorder.init_t_cam().has_value());
  if (recorder.init_t_cam()) {
    init.Set("data_time_s", *recorder.init_t_cam() - *recorder.first_t())
        .Set("wall_time_s", OptionalNumber(recorder.init_wall_s()));
  } else {
    init.Set("last_reason", recorder.last_init_reason()).Set("last_message", recorder.last_init_message());
    vio::io::Json reasons = vio::io::Json::Object();
    for (const auto& [reason, frames] : recorder.init_reason_frames()) reasons.Set(reason, frames);
    init.Set("frames_by_reason", std::move(reasons));
  }
  double pipeline_s = 0.0;
  for (const FrameRow& r : recorder.rows()) pipeline_s += r.output.times.total_ms * 1e-3;
  vio::io::Json speed = StageTimes(recorder.rows());
  speed.Set("data_s", data_s)
      .Set("wall_s", wall_s)
      .Set("x_real_time", wall_s > 0.0 ? data_s / wall_s : NAN)
      .Set("prefetch_images", FLAGS_prefetch_images)
      .Set("image_read_ms_mean", played->images_read > 0 ? 1e3 * played->image_read_s / played->images_read : NAN)
      .Set("pipeline_s", pipeline_s)
      .Set("x_real_time_pipeline", pipeline_s > 0.0 ? data_s / pipeline_s : NAN);

  std::vector<double> peak_by_minute, rss_by_minute, frame_ms_by_minute, frame_cpu_ms_by_minute;
  for (const MinuteStats& m : recorder.minutes()) {
    peak_by_minute.push_back(m.peak_rss_mb);
    rss_by_minute.push_back(m.rss_mb);
    frame_ms_by_minute.push_back(m.frame_ms_mean);
    frame_cpu_ms_by_minute.push_back(m.frame_cpu_ms_mean);
  }
  vio::io::Json memory = vio::io::Json::Object();
  memory.Set("peak_rss_mb", vio::io::PeakRssMb())
      .Set("peak_rss_mb_by_data_minute", vio::io::Json::Array(peak_by_minute))
      .Set("rss_mb_by_data_minute", vio::io::Json::Array(rss_by_minute));
  speed.Set("frame_ms_mean_by_data_minute", vio::io::Json::Array(frame_ms_by_minute))
      .Set("frame_cpu_ms_mean_by_data_minute", vio::io::Json::Array(frame_cpu_ms_by_minute));

  vio::io::Json summary = vio::io::Json::Object();
  summary.Set("dataset", FLAGS_dataset)
      .Set("config", FLAGS_config.empty() ? vio::io::Json() : vio::io::Json(FLAGS_config))
      .Set("time_shift_ms", FLAGS_time_shift_ms)
      .Set("frames", stats.frames_received)
      .Set("frames_tracked", frames_tracked)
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
      .Set("faults", FaultsJson(*dataset, *played, stats, recorder.rows()))
      .Set("speed", std::move(speed))
      .Set("memory", std::move(memory))
      .Set("truth", TruthJson(*truth));

  // Calibration: the newest estimate, i.e. the end of the last segment.
  summary.Set("final", segments.empty() ? vio::io::Json() : CalibrationJson(segments.back().outputs.back()));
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
  summary.Set("evaluation_whole_run", dataset->groundtruth().empty() || trajectory.empty()
                                          ? vio::io::Json()
                                          : WholeRunEvaluation(*dataset, trajectory));
  if (Status s = vio::io::WriteJsonFile((out_dir / "summary.json").string(), summary); !s.ok()) return s;
  std::printf("%s\n", summary.Dump().c_str());
  return Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage("vio_run --dataset DIR --out DIR [--config FILE] [--time_shift_ms X] [--max_seconds S]");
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
