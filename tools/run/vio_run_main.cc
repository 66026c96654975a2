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
//   timing.csv                       per frame: stage, wall-clock ms of each stage, then the pipeline
//                                    thread's CPU ms of the frontend, estimator, solve and frame, landmarks
//                                    and solver iterations
//   summary.json                     init time, resets, final calibration, speed (x real time of the
//                                    whole run, and of the pipeline alone without image decoding;
//                                    image_read_ms_mean: the pipeline thread's wait for each image),
//                                    peak memory (also after each minute of data), and with
//                                    groundtruth ATE/RPE and calibration errors
// Truth for the calibration errors: the simulator's truth.yaml (time shifts by vio_timeshift
// followed) when present, else cam0/sensor.yaml; --time_shift_ms moves its td by -X ms.
// After an estimator reset the pipeline re-initializes in a new world frame, so each tracking
// segment is evaluated on its own; the top-level figures are those of the longest segment.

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
         "frontend_cpu_ms,estimator_cpu_ms,solve_cpu_ms,total_cpu_ms,landmarks,iterations\n";
  for (const FrameRow& r : rows) {
    const vio::PipelineFrameOutput& o = r.output;
    const bool solved = o.stage == vio::PipelineStage::kTracking && o.estimate;
    const vio::EstimatorFrameOutput none;
    const vio::EstimatorFrameOutput& e = solved ? *o.estimate : none;
    out << r.t_cam_ns << ',' << vio::ToString(o.stage) << ',' << o.num_features << ',' << o.times.frontend_ms << ','
        << o.times.initializer_ms << ',' << o.times.estimator_ms << ',' << e.solve_ms << ',' << e.marginalization_ms
        << ',' << o.times.total_ms << ',' << o.times.frontend_cpu_ms << ',' << o.times.estimator_cpu_ms << ','
        << e.solve_cpu_ms << ',' << o.times.total_cpu_ms << ',' << e.num_landmarks << ',' << e.solver_iterations
        << '\n';
  }
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

/// Collects the pipeline's outputs into rows and tracking segments, and logs progress.
class RunRecorder {
 public:
  RunRecorder(vio::TimestampNs origin_ns, Clock::time_point start) : origin_ns_(origin_ns), start_(start) {}

  void Add(const vio::PipelineFrameOutput& o) {
    rows_.push_back({origin_ns_ + vio::SecondsToNs(o.t_cam), o});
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
    while (o.t_cam - *first_t_ >= 60.0 * (peak_rss_mb_by_minute_.size() + 1)) {
      peak_rss_mb_by_minute_.push_back(vio::io::PeakRssMb());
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
  /// Peak RSS (MiB) when each whole minute of camera data had been processed.
  const std::vector<double>& peak_rss_mb_by_minute() const { return peak_rss_mb_by_minute_; }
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
  std::vector<double> peak_rss_mb_by_minute_;
  double next_progress_t_ = -1e300;
  int frames_since_progress_ = 0;
  double last_progress_wall_ = 0.0;
};

/// The pipeline as the dataset player's consumer; its outputs go to the recorder as they come.
class PipelineConsumer : public vio::io::PlaybackConsumer {
 public:
  PipelineConsumer(vio::VioPipeline* pipeline, RunRecorder* recorder) : pipeline_(pipeline), recorder_(recorder) {}
  Status AddImu(const vio::ImuSample& sample) override { return pipeline_->AddImu(sample); }
  Status AddImage(double t_cam, const cv::Mat& image) override { return pipeline_->AddImage(t_cam, image); }
  void AfterMeasurement() override {
    for (const vio::PipelineFrameOutput& o : pipeline_->TakeOutputs()) recorder_->Add(o);
  }

 private:
  vio::VioPipeline* pipeline_;
  RunRecorder* recorder_;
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
  pipeline->Flush();
  consumer.AfterMeasurement();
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

  vio::io::Json memory = vio::io::Json::Object();
  memory.Set("peak_rss_mb", vio::io::PeakRssMb())
      .Set("peak_rss_mb_by_data_minute", vio::io::Json::Array(recorder.peak_rss_mb_by_minute()));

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
      .Set("speed", std::move(speed))
      .Set("memory", std::move(memory))
      .Set("truth", TruthJson(*truth));

  // Calibration: the newest estimate, i.e. the end of the last segment.
  summary.Set("final", segments.empty() ? vio::io::Json() : CalibrationJson(segments.back().outputs.back()));
  summary.Set("calibration_error", segments.empty() ? vio::io::Json() : CalibrationErrorJson(segments.back(), *truth));

  const Segment* longest = LongestSegment(segments);

  vio::io::Json evaluation;
  if (!dataset->groundtruth().empty() && longest != nullptr) {
    vio::io::Trajectory groundtruth;
    for (const vio::io::GroundTruthRecord& g : dataset->groundtruth())
      groundtruth.push_back({g.t_ns, vio::Pose(g.q_w_b, g.p_w_b)});
    const StatusOr<vio::eval::EvaluationResult> result =
        vio::eval::EvaluateTrajectory(groundtruth, longest->poses, vio::eval::EvaluationOptions());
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
