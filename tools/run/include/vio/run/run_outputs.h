#pragma once
// vio_run's outputs, shared by the tools that run the pipeline (vio_run, vio_mavlink): the frames
// of a run recorded as they come (RunRecorder, which also logs progress). calibration.csv and
// timing.csv are streamed to the output folder frame by frame; what stays in memory is what the
// end of the run needs: the trajectory (every segment's poses and states, for trajectory.tum /
// .csv and the evaluation), camera 0's td per state, the per-stage frame times for the summary's
// percentiles and counts. That is about 200 bytes per frame, where keeping every frame's output
// cost about 1.6 kB (2.4 MiB per minute of 20 Hz data in the soak). See vio_run_main.cc for the
// files' columns.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vio/backend/pipeline.h"
#include "vio/core/status.h"
#include "vio/core/time.h"
#include "vio/io/trajectory.h"

namespace vio::run {

using Clock = std::chrono::steady_clock;

/// Per minute of camera data: memory and per-frame time (wall and the pipeline thread's processor
/// time, PipelineTimes::total_ms / total_cpu_ms).
struct MinuteStats {
  double peak_rss_mb = 0.0;
  double rss_mb = 0.0;
  /// Of the RSS, what the recorder itself holds (RunRecorder::HeldMb): RSS minus this is the
  /// pipeline's and the dataset's.
  double recorder_mb = 0.0;
  int frames = 0;
  double frame_ms_mean = 0.0;
  double frame_cpu_ms_mean = 0.0;
};

/// Camera 0's td at one state.
struct TdSample {
  double t_cam = 0.0;
  double td = 0.0;
};

/// A stretch of tracking between two (re-)initializations; its poses share one world frame.
struct Segment {
  vio::io::Trajectory poses;
  std::vector<vio::io::VelocityAndBiases> states;
  std::vector<TdSample> td;          ///< One per pose.
  vio::EstimatorFrameOutput newest;  ///< The output of the segment's last state.
};

/// Frame times (ms) by stage over the run, rejected frames left out: the summary's percentiles.
struct StageSamples {
  std::vector<double> total, frontend;
  std::vector<double> estimator, solve, marginalization;  ///< Frames the estimator solved.
  std::vector<double> initializer;                        ///< The other frames.
};

/// Wall-clock seconds since `start`.
double WallSecondsSince(Clock::time_point start);

/// Records the pipeline's outputs frame by frame and logs progress.
class RunRecorder {
 public:
  /// Opens calibration.csv (one row per state and camera; `camera_names[i]`: the dataset name,
  /// cam0, ..., of the pipeline's camera i) and timing.csv in `out_dir`, which must exist; an
  /// empty `out_dir` records without files.
  static StatusOr<RunRecorder> Create(const std::string& out_dir, std::vector<std::string> camera_names,
                                      vio::TimestampNs origin_ns, Clock::time_point start, double progress_every_s);

  void Add(const vio::PipelineFrameOutput& o);
  /// Writes trajectory.tum and trajectory.csv (every segment's poses, one increasing stamp order)
  /// and closes the streamed files; an error when any write of the run failed.
  Status Finish();

  const std::vector<Segment>& segments() const { return segments_; }
  const StageSamples& stage_samples() const { return stage_samples_; }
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
  int frames_tracked() const { return frames_tracked_; }
  /// Frames not rejected that had no tracked feature.
  int frames_without_features() const { return frames_without_features_; }
  /// Rejected frames by the stage their message names first ("frontend", "estimator", ...).
  const std::map<std::string, int>& rejected_by_stage() const { return rejected_by_stage_; }
  /// The pipeline's wall time over all frames (s).
  double pipeline_s() const { return pipeline_s_; }
  /// Memory the recorder's arrays hold now (their capacity, MiB).
  double HeldMb() const;

 private:
  RunRecorder(std::string out_dir, std::vector<std::string> camera_names, vio::TimestampNs origin_ns,
              Clock::time_point start, double progress_every_s);

  void CountFrame(const vio::PipelineFrameOutput& o);
  void CountInitializing(const vio::PipelineFrameOutput& o);
  void CloseMinute();
  void AddEstimate(const vio::PipelineFrameOutput& o);
  void WriteTimingRow(const vio::PipelineFrameOutput& o);
  void WriteCalibrationRows(const vio::EstimatorFrameOutput& e);
  void LogProgress(const vio::PipelineFrameOutput& o);

  std::string out_dir_;
  std::vector<std::string> camera_names_;
  vio::TimestampNs origin_ns_;
  Clock::time_point start_;
  double progress_every_s_;
  std::ofstream calibration_csv_;
  std::ofstream timing_csv_;
  std::vector<Segment> segments_;
  bool in_segment_ = false;
  StageSamples stage_samples_;
  std::optional<double> first_t_;
  double last_t_ = 0.0;
  std::optional<double> init_t_cam_;
  std::optional<double> init_wall_s_;
  std::string last_init_reason_ = "none";
  std::string last_init_message_;
  std::map<std::string, int> init_reason_frames_;
  int frames_tracked_ = 0;
  int frames_without_features_ = 0;
  std::map<std::string, int> rejected_by_stage_;
  double pipeline_s_ = 0.0;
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

}  // namespace vio::run
