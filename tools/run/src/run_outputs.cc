#include "vio/run/run_outputs.h"

#include <filesystem>
#include <fstream>

#include "vio/io/euroc.h"

namespace vio::run {
namespace {

namespace fs = std::filesystem;

Status WriteCalibrationCsv(const std::string& path, const std::vector<Segment>& segments,
                           const std::vector<std::string>& camera_names, vio::TimestampNs origin_ns) {
  std::ofstream out(path);
  if (!out) return Status::Error(path + ": cannot open for writing");
  out << "#t[s],segment,camera,td_ms,qx,qy,qz,qw,px,py,pz,intrinsics\n";
  out.precision(10);
  for (size_t s = 0; s < segments.size(); ++s) {
    for (const vio::EstimatorFrameOutput& e : segments[s].outputs) {
      const std::string t = vio::io::FormatNsAsSeconds(origin_ns + vio::SecondsToNs(e.t_imu));
      for (const vio::CameraEstimate& c : e.cameras) {
        const Eigen::Quaterniond& q = c.T_b_c.q();
        const Eigen::Vector3d& p = c.T_b_c.p();
        out << t << ',' << s << ',' << camera_names.at(c.camera) << ',' << c.td * 1e3 << ',' << q.x() << ',' << q.y()
            << ',' << q.z() << ',' << q.w() << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',';
        if (c.intrinsics) {
          for (Eigen::Index i = 0; i < c.intrinsics->size(); ++i) out << (i > 0 ? " " : "") << (*c.intrinsics)(i);
        }
        out << '\n';
      }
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

}  // namespace

double WallSecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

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

Status WriteRunFiles(const std::string& out_dir, const RunRecorder& recorder,
                     const std::vector<std::string>& camera_names, TimestampNs origin_ns) {
  const std::vector<Segment>& segments = recorder.segments();
  std::vector<vio::io::VelocityAndBiases> states;
  const vio::io::Trajectory trajectory = WholeTrajectory(segments, &states);
  const fs::path out(out_dir);
  if (Status s = vio::io::WriteTum((out / "trajectory.tum").string(), trajectory); !s.ok()) return s;
  if (Status s = vio::io::WriteEurocCsv((out / "trajectory.csv").string(), trajectory, states); !s.ok()) return s;
  if (Status s = WriteCalibrationCsv((out / "calibration.csv").string(), segments, camera_names, origin_ns); !s.ok())
    return s;
  if (Status s = WriteTimingCsv((out / "timing.csv").string(), recorder.rows()); !s.ok()) return s;
  return Status::Ok();
}

}  // namespace vio::run
