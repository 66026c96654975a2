#pragma once
// vio_run's outputs, shared by the tools that run the pipeline (vio_run, vio_mavlink): the frames
// of a run collected into rows and tracking segments (RunRecorder, which also logs progress), and
// the files written from them (trajectory.tum, trajectory.csv, calibration.csv, timing.csv; see
// vio_run_main.cc for their columns).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glog/logging.h>

#include "vio/backend/pipeline.h"
#include "vio/core/status.h"
#include "vio/core/time.h"
#include "vio/io/process.h"
#include "vio/io/trajectory.h"

namespace vio::run {

using Clock = std::chrono::steady_clock;

/// One frame of the run, as written to timing.csv.
struct FrameRow {
  vio::TimestampNs t_cam_ns = 0;
  vio::PipelineFrameOutput output;
};

/// Per minute of camera data: memory and per-frame time (wall and the pipeline thread's processor
/// time, PipelineTimes::total_ms / total_cpu_ms).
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

/// Wall-clock seconds since `start`.
double WallSecondsSince(Clock::time_point start);

/// Collects the pipeline's outputs into rows and tracking segments, and logs progress.
class RunRecorder {
 public:
  RunRecorder(vio::TimestampNs origin_ns, Clock::time_point start, double progress_every_s)
      : origin_ns_(origin_ns), start_(start), progress_every_s_(progress_every_s) {}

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
    // A state per camera-0 frame: the estimate after another camera's frame is the same state
    // (estimator_interface.h), its calibration repeated at the next camera-0 frame.
    if (o.estimate && o.camera == 0) AddEstimate(o);
    if (o.stage == vio::PipelineStage::kReset) in_segment_ = false;
    ++frames_since_progress_;
    if (o.t_cam >= next_progress_t_) LogProgress(o);
    minute_wall_ms_ += o.times.total_ms;
    minute_cpu_ms_ += o.times.total_cpu_ms;
    ++minute_frames_;
    while (o.t_cam - *first_t_ >= 60.0 * (minutes_.size() + 1)) CloseMinute();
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
  void CloseMinute() {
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

  void AddEstimate(const vio::PipelineFrameOutput& o) {
    const vio::EstimatorFrameOutput& e = *o.estimate;
    if (!in_segment_) {
      segments_.emplace_back();
      in_segment_ = true;
      if (!init_t_cam_) {
        init_t_cam_ = o.t_cam;
        init_wall_s_ = WallSecondsSince(start_);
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
    const double wall = WallSecondsSince(start_);
    const double fps = frames_since_progress_ / std::max(1e-9, wall - last_progress_wall_);
    const double data_s = o.t_cam - *first_t_;
    std::string state = vio::ToString(o.stage);
    if (o.stage == vio::PipelineStage::kInitializing) state += " (" + vio::ToString(o.init_status) + ")";
    const double rss = vio::io::PeakRssMb();
    char line[320];
    if (o.estimate) {
      std::snprintf(line, sizeof(line),
                    "t = %7.2f s  %-12s td = %7.2f ms  features %3d  %6.1f fps  x%.1f real time  peak RSS %.0f MiB",
                    data_s, state.c_str(), o.estimate->camera0().td * 1e3, o.num_features, fps,
                    data_s / std::max(1e-9, wall), rss);
    } else {
      std::snprintf(line, sizeof(line),
                    "t = %7.2f s  %-12s %s  features %3d  %6.1f fps  x%.1f real time  peak RSS %.0f MiB", data_s,
                    state.c_str(), o.message.c_str(), o.num_features, fps, data_s / std::max(1e-9, wall), rss);
    }
    LOG(INFO) << line;
    next_progress_t_ = o.t_cam + progress_every_s_;
    frames_since_progress_ = 0;
    last_progress_wall_ = wall;
  }

  vio::TimestampNs origin_ns_;
  Clock::time_point start_;
  double progress_every_s_;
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

/// Every segment's poses (and states) in one increasing stamp order: the written trajectory.
vio::io::Trajectory WholeTrajectory(const std::vector<Segment>& segments,
                                    std::vector<vio::io::VelocityAndBiases>* states = nullptr);

/// trajectory.tum and trajectory.csv (every segment's poses, one increasing stamp order),
/// calibration.csv (one row per frame and camera; `camera_names[i]`: the dataset name, cam0, ...,
/// of the pipeline's camera i) and timing.csv into `out_dir` (which must exist).
Status WriteRunFiles(const std::string& out_dir, const RunRecorder& recorder,
                     const std::vector<std::string>& camera_names, TimestampNs origin_ns);

}  // namespace vio::run
