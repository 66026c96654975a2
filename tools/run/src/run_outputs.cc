#include "vio/run/run_outputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>

#include <glog/logging.h>

#include "vio/io/process.h"

namespace vio::run {
namespace {

namespace fs = std::filesystem;

/// What a rejected frame's message says first: the stage that refused it ("frontend", "estimator", ...).
std::string RejectionKind(const std::string& message) {
  const size_t colon = message.find(':');
  return colon == std::string::npos ? message.substr(0, 40) : message.substr(0, colon);
}

Status OpenCsv(const fs::path& path, const char* header, std::ofstream* out) {
  out->open(path);
  if (!*out) return Status::Error(path.string() + ": cannot open for writing");
  *out << header;
  return Status::Ok();
}

Status CloseCsv(const fs::path& path, std::ofstream* out) {
  if (!out->is_open()) return Status::Ok();
  out->close();
  if (!*out) return Status::Error(path.string() + ": write failed");
  return Status::Ok();
}

}  // namespace

double WallSecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

RunRecorder::RunRecorder(std::string out_dir, std::vector<std::string> camera_names, vio::TimestampNs origin_ns,
                         Clock::time_point start, double progress_every_s)
    : out_dir_(std::move(out_dir)),
      camera_names_(std::move(camera_names)),
      origin_ns_(origin_ns),
      start_(start),
      progress_every_s_(progress_every_s) {}

StatusOr<RunRecorder> RunRecorder::Create(const std::string& out_dir, std::vector<std::string> camera_names,
                                          vio::TimestampNs origin_ns, Clock::time_point start,
                                          double progress_every_s) {
  RunRecorder recorder(out_dir, std::move(camera_names), origin_ns, start, progress_every_s);
  if (out_dir.empty()) return recorder;
  const fs::path out(out_dir);
  if (Status s = OpenCsv(out / "calibration.csv", "#t[s],segment,camera,td_ms,qx,qy,qz,qw,px,py,pz,intrinsics\n",
                         &recorder.calibration_csv_);
      !s.ok()) {
    return s;
  }
  recorder.calibration_csv_.precision(10);
  if (Status s =
          OpenCsv(out / "timing.csv",
                  "#t_cam_ns,stage,features,frontend_ms,initializer_ms,estimator_ms,solve_ms,marginalization_"
                  "ms,total_ms,frontend_cpu_ms,estimator_cpu_ms,solve_cpu_ms,total_cpu_ms,landmarks,iterations\n",
                  &recorder.timing_csv_);
      !s.ok()) {
    return s;
  }
  return recorder;
}

void RunRecorder::Add(const vio::PipelineFrameOutput& o) {
  if (!first_t_) first_t_ = o.t_cam;
  last_t_ = o.t_cam;
  CountFrame(o);
  WriteTimingRow(o);
  if (o.stage == vio::PipelineStage::kInitializing && o.init_status != vio::InitStatus::kSucceeded) {
    CountInitializing(o);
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

void RunRecorder::CountFrame(const vio::PipelineFrameOutput& o) {
  pipeline_s_ += o.times.total_ms * 1e-3;
  if (o.stage == vio::PipelineStage::kTracking) ++frames_tracked_;
  if (o.stage == vio::PipelineStage::kRejected) {
    ++rejected_by_stage_[RejectionKind(o.message)];
    return;
  }
  if (o.num_features == 0) ++frames_without_features_;
  stage_samples_.total.push_back(o.times.total_ms);
  stage_samples_.frontend.push_back(o.times.frontend_ms);
  if (o.stage == vio::PipelineStage::kTracking && o.estimate) {
    stage_samples_.estimator.push_back(o.times.estimator_ms);
    stage_samples_.solve.push_back(o.estimate->solve_ms);
    stage_samples_.marginalization.push_back(o.estimate->marginalization_ms);
  } else {
    stage_samples_.initializer.push_back(o.times.initializer_ms);
  }
}

void RunRecorder::CountInitializing(const vio::PipelineFrameOutput& o) {
  // A sequence that ends at rest would otherwise hide why the moving part did not initialize.
  const bool still = o.init_status == vio::InitStatus::kStaticWaitingForMotion;
  if (!still || last_init_message_.empty()) {
    last_init_reason_ = vio::ToString(o.init_reason);
    last_init_message_ = o.message;
  }
  ++init_reason_frames_[still ? "static_waiting_for_motion" : vio::ToString(o.init_reason)];
}

void RunRecorder::CloseMinute() {
  MinuteStats m;
  m.peak_rss_mb = vio::io::PeakRssMb();
  m.rss_mb = vio::io::CurrentRssMb();
  m.recorder_mb = HeldMb();
  m.frames = minute_frames_;
  m.frame_ms_mean = minute_frames_ > 0 ? minute_wall_ms_ / minute_frames_ : NAN;
  m.frame_cpu_ms_mean = minute_frames_ > 0 ? minute_cpu_ms_ / minute_frames_ : NAN;
  minutes_.push_back(m);
  minute_wall_ms_ = minute_cpu_ms_ = 0.0;
  minute_frames_ = 0;
}

void RunRecorder::AddEstimate(const vio::PipelineFrameOutput& o) {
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
  segment.td.push_back({e.t_cam, e.camera0().td});
  segment.newest = e;
  WriteCalibrationRows(e);
}

void RunRecorder::WriteTimingRow(const vio::PipelineFrameOutput& o) {
  if (!timing_csv_.is_open()) return;
  const bool solved = o.stage == vio::PipelineStage::kTracking && o.estimate;
  const vio::EstimatorFrameOutput none;
  const vio::EstimatorFrameOutput& e = solved ? *o.estimate : none;
  timing_csv_ << origin_ns_ + vio::SecondsToNs(o.t_cam) << ',' << vio::ToString(o.stage) << ',' << o.num_features << ','
              << o.times.frontend_ms << ',' << o.times.initializer_ms << ',' << o.times.estimator_ms << ','
              << e.solve_ms << ',' << e.marginalization_ms << ',' << o.times.total_ms << ',' << o.times.frontend_cpu_ms
              << ',' << o.times.estimator_cpu_ms << ',' << e.solve_cpu_ms << ',' << o.times.total_cpu_ms << ','
              << e.num_landmarks << ',' << e.solver_iterations << '\n';
}

void RunRecorder::WriteCalibrationRows(const vio::EstimatorFrameOutput& e) {
  if (!calibration_csv_.is_open()) return;
  const std::string t = vio::io::FormatNsAsSeconds(origin_ns_ + vio::SecondsToNs(e.t_imu));
  const size_t segment = segments_.size() - 1;
  for (const vio::CameraEstimate& c : e.cameras) {
    const Eigen::Quaterniond& q = c.T_b_c.q();
    const Eigen::Vector3d& p = c.T_b_c.p();
    calibration_csv_ << t << ',' << segment << ',' << camera_names_.at(c.camera) << ',' << c.td * 1e3 << ',' << q.x()
                     << ',' << q.y() << ',' << q.z() << ',' << q.w() << ',' << p.x() << ',' << p.y() << ',' << p.z()
                     << ',';
    if (c.intrinsics) {
      for (Eigen::Index i = 0; i < c.intrinsics->size(); ++i) {
        calibration_csv_ << (i > 0 ? " " : "") << (*c.intrinsics)(i);
      }
    }
    calibration_csv_ << '\n';
  }
}

void RunRecorder::LogProgress(const vio::PipelineFrameOutput& o) {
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

double RunRecorder::HeldMb() const {
  const auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  size_t held = bytes(segments_);
  for (const Segment& s : segments_) held += bytes(s.poses) + bytes(s.states) + bytes(s.td);
  for (const std::vector<double>* v :
       {&stage_samples_.total, &stage_samples_.frontend, &stage_samples_.estimator, &stage_samples_.solve,
        &stage_samples_.marginalization, &stage_samples_.initializer}) {
    held += bytes(*v);
  }
  return static_cast<double>(held) / (1024.0 * 1024.0);
}

Status RunRecorder::Finish() {
  if (out_dir_.empty()) return Status::Ok();
  const fs::path out(out_dir_);
  if (Status s = CloseCsv(out / "calibration.csv", &calibration_csv_); !s.ok()) return s;
  if (Status s = CloseCsv(out / "timing.csv", &timing_csv_); !s.ok()) return s;
  std::vector<vio::io::VelocityAndBiases> states;
  const vio::io::Trajectory trajectory = WholeTrajectory(segments_, &states);
  if (Status s = vio::io::WriteTum((out / "trajectory.tum").string(), trajectory); !s.ok()) return s;
  return vio::io::WriteEurocCsv((out / "trajectory.csv").string(), trajectory, states);
}

vio::io::Trajectory WholeTrajectory(const std::vector<Segment>& segments,
                                    std::vector<vio::io::VelocityAndBiases>* states) {
  vio::io::Trajectory trajectory;
  for (const Segment& s : segments) {
    for (size_t i = 0; i < s.poses.size(); ++i) {
      if (!trajectory.empty() && s.poses[i].t_ns <= trajectory.back().t_ns) continue;
      trajectory.push_back(s.poses[i]);
      if (states != nullptr) states->push_back(s.states[i]);
    }
  }
  return trajectory;
}

}  // namespace vio::run
