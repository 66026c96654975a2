#include "vio/sim/recorded_imu.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "vio/core/imu.h"
#include "vio/core/so3.h"
#include "vio/core/stats.h"
#include "vio/io/trajectory.h"

namespace vio::sim {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

/// Samples per window of window_s at the recording's mean rate, at least one (the recording has two or more).
size_t SamplesPerWindow(const RecordedImu& imu, double window_s) {
  const std::vector<io::ImuRecord>& r = imu.records;
  const double period = NsToSeconds(r.back().t_ns - r.front().t_ns) / static_cast<double>(r.size() - 1);
  return static_cast<size_t>(std::max(1L, std::lround(window_s / period)));
}

/// Rotation integrated from the bias-corrected gyro over consecutive windows of the recording.
struct GyroWindows {
  std::vector<TimestampNs> t0_ns, t1_ns;
  std::vector<Eigen::Quaterniond> q_0_1;  ///< Body at the window's end in body at its start.
};

GyroWindows IntegrateGyroWindows(const RecordedImu& imu, double window_s) {
  GyroWindows w;
  const std::vector<io::ImuRecord>& r = imu.records;
  if (r.size() < 2) return w;
  const size_t n = SamplesPerWindow(imu, window_s);
  for (size_t i = 0; i + n < r.size(); i += n) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    for (size_t k = i; k < i + n; ++k) {
      const double dt = NsToSeconds(r[k + 1].t_ns - r[k].t_ns);
      Eigen::Vector3d bg, ba;
      imu.BiasesAt(r[k].t_ns + (r[k + 1].t_ns - r[k].t_ns) / 2, &bg, &ba);
      q = q * so3::ExpQuaternion((0.5 * (r[k].gyro + r[k + 1].gyro) - bg) * dt);
    }
    w.t0_ns.push_back(r[i].t_ns);
    w.t1_ns.push_back(r[i + n].t_ns);
    w.q_0_1.push_back(q.normalized());
  }
  return w;
}

/// Angle (rad) per window lying within the trajectory's span when its t = 0 is origin_ns.
std::vector<double> WindowErrors(const Trajectory& trajectory, TimestampNs origin_ns, const GyroWindows& w) {
  std::vector<double> errors;
  for (size_t i = 0; i < w.q_0_1.size(); ++i) {
    const double t0 = NsToSeconds(w.t0_ns[i] - origin_ns), t1 = NsToSeconds(w.t1_ns[i] - origin_ns);
    if (t0 < trajectory.t_begin() || t1 > trajectory.t_end()) continue;
    const Eigen::Quaterniond q_traj = trajectory.T_w_b(t0).q().conjugate() * trajectory.T_w_b(t1).q();
    errors.push_back(so3::Log(q_traj.conjugate() * w.q_0_1[i]).norm());
  }
  return errors;
}

double Rms(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return values.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(values.size()));
}

/// Windows, median, max and RMS of per-window errors.
struct Summary {
  int windows = 0;
  double median = 0.0, max = 0.0, rms = 0.0;
};

Summary Summarize(const std::vector<double>& errors) {
  if (errors.empty()) return {};
  return {static_cast<int>(errors.size()), Median(errors), *std::max_element(errors.begin(), errors.end()),
          Rms(errors)};
}

double MedianInterval(const io::Trajectory& poses) {
  std::vector<double> steps;
  for (size_t k = 1; k < poses.size(); ++k) steps.push_back(NsToSeconds(poses[k].t_ns - poses[k - 1].t_ns));
  return Median(steps);
}

/// The groundtruth's bias columns, when it has them (EuRoC CSV with 17 columns); a TUM file or a
/// pose-only CSV gives none, and the hybrid's true biases are then zero.
std::vector<io::GroundTruthRecord> ReadBiases(const std::string& groundtruth_path) {
  StatusOr<std::vector<io::GroundTruthRecord>> rows = io::ReadGroundTruthCsv(groundtruth_path);
  if (!rows.ok() || rows->empty() || !rows->front().has_velocity_and_biases) return {};
  return std::move(rows).value();
}

/// The spline's duration: the requested one, or (0) to the end of the IMU less the delay search range
/// and a sample when it ends first (the spline itself stops at the poses' end).
double SplineDuration(const io::Trajectory& poses, const SplineFitOptions& spline, double requested_s,
                      const RecordedImu& imu, const HybridImuOptions& options, double imu_rate_hz) {
  if (requested_s != 0.0) return requested_s;
  const TimestampNs t0_ns = poses.front().t_ns + SecondsToNs(std::max(spline.start_s, spline.knot_spacing_s));
  const double imu_left = NsToSeconds(imu.records.back().t_ns - t0_ns) - options.max_delay_s - 1.0 / imu_rate_hz;
  return imu_left > 0.0 ? imu_left : 0.0;
}

/// The groundtruth fused with the IMU, splined at the IMU's mean interval (not the median: EuRoC's
/// IMU steps are 5 ms +- 0.13 us, their median 4.99994 ms, and knots that much too dense drift 1.7 ms
/// from the samples over V1_01). Leaves `spline` and `*origin_ns` as FitSplineTrajectory does.
StatusOr<std::shared_ptr<const Trajectory>> FusedSpline(const io::Trajectory& poses, const RecordedImu& imu,
                                                        double delay_s, const HybridImuOptions& options,
                                                        double requested_duration_s, double imu_rate_hz,
                                                        SplineFitOptions* spline, TimestampNs* origin_ns) {
  StatusOr<io::Trajectory> fused = FuseGroundtruthWithImu(poses, imu, delay_s, options.fusion);
  if (!fused.ok()) return fused.status();
  spline->knot_spacing_s =
      NsToSeconds(fused->back().t_ns - fused->front().t_ns) / static_cast<double>(fused->size() - 1);
  spline->duration_s = SplineDuration(*fused, *spline, requested_duration_s, imu, options, imu_rate_hz);
  StatusOr<std::unique_ptr<Trajectory>> fitted = FitSplineTrajectory(*fused, *spline, origin_ns);
  if (!fitted.ok()) return Status::Error("the motion fused with the IMU: " + fitted.status().message());
  // The fused motion ends with the IMU: a requested span it does not reach is an error, not a
  // shorter sequence.
  if (requested_duration_s > 0.0 && (*fitted)->t_end() < requested_duration_s - 1e-3) {
    return Status::Error("the IMU covers only " + std::to_string((*fitted)->t_end()) + " s of the requested " +
                         std::to_string(requested_duration_s) + " s");
  }
  return std::shared_ptr<const Trajectory>(std::move(fitted).value());
}

}  // namespace

Status HybridImuOptions::Validate() const {
  if (imu_path.empty()) return Status::Error("imu_from: an IMU file is required");
  if (!(window_s > 0.0) || !std::isfinite(window_s)) return Status::Error("imu_from: window_s must be > 0");
  if (!(max_delay_s > 0.0) || !std::isfinite(max_delay_s)) return Status::Error("imu_from: max_delay_s must be > 0");
  if (!(accel_window_s > 0.0) || !std::isfinite(accel_window_s))
    return Status::Error("imu_from: accel_window_s must be > 0");
  if (!(max_median_error_deg > 0.0)) return Status::Error("imu_from: max_median_error_deg must be > 0");
  return fusion.Validate();
}

GyroAgreement MeasureGyroAgreement(const Trajectory& trajectory, TimestampNs origin_ns, const RecordedImu& imu,
                                   double window_s) {
  const Summary s = Summarize(WindowErrors(trajectory, origin_ns, IntegrateGyroWindows(imu, window_s)));
  return {s.windows, s.median * kRadToDeg, s.max * kRadToDeg, s.rms * kRadToDeg};
}

AccelAgreement MeasureAccelAgreement(const Trajectory& trajectory, TimestampNs origin_ns, const RecordedImu& imu,
                                     double window_s) {
  const std::vector<io::ImuRecord>& r = imu.records;
  if (r.size() < 2) return {};
  auto t_of = [origin_ns](TimestampNs t_ns) { return NsToSeconds(t_ns - origin_ns); };
  auto world_accel = [&](size_t k) {
    Eigen::Vector3d bg, ba;
    imu.BiasesAt(r[k].t_ns, &bg, &ba);
    return Eigen::Vector3d(trajectory.T_w_b(t_of(r[k].t_ns)).q() * (r[k].accel - ba) + GravityWorld());
  };
  const size_t n = SamplesPerWindow(imu, window_s);
  std::vector<double> errors;
  for (size_t i = 0; i + n < r.size(); i += n) {
    const double t0 = t_of(r[i].t_ns), t1 = t_of(r[i + n].t_ns);
    if (t0 < trajectory.t_begin() || t1 > trajectory.t_end()) continue;
    Eigen::Vector3d dv = Eigen::Vector3d::Zero();
    Eigen::Vector3d a = world_accel(i);
    for (size_t k = i; k < i + n; ++k) {
      const Eigen::Vector3d next = world_accel(k + 1);
      dv += 0.5 * (a + next) * NsToSeconds(r[k + 1].t_ns - r[k].t_ns);
      a = next;
    }
    errors.push_back((trajectory.Evaluate(t1).v_w_b - trajectory.Evaluate(t0).v_w_b - dv).norm());
  }
  const Summary s = Summarize(errors);
  return {s.windows, s.median, s.max, s.rms};
}

StatusOr<double> EstimateGroundtruthDelay(const Trajectory& trajectory, TimestampNs groundtruth_origin_ns,
                                          const RecordedImu& imu, double window_s, double max_delay_s) {
  const GyroWindows windows = IntegrateGyroWindows(imu, window_s);
  constexpr double kStep = 1e-4;
  const int steps = static_cast<int>(std::ceil(max_delay_s / kStep));
  auto cost = [&](int k) {
    const std::vector<double> e = WindowErrors(trajectory, groundtruth_origin_ns - SecondsToNs(k * kStep), windows);
    return e.size() < 2 ? std::nan("") : Rms(e);
  };
  std::vector<double> costs;
  for (int k = -steps; k <= steps; ++k) costs.push_back(cost(k));
  int best = -1;
  for (int i = 0; i < static_cast<int>(costs.size()); ++i) {
    if (std::isfinite(costs[i]) && (best < 0 || costs[i] < costs[best])) best = i;
  }
  if (best < 0)
    return Status::Error("the IMU and the groundtruth share less than two " + std::to_string(window_s) +
                         " s windows: they do not overlap in time");
  if (best == 0 || best + 1 == static_cast<int>(costs.size()) || !std::isfinite(costs[best - 1]) ||
      !std::isfinite(costs[best + 1])) {
    return Status::Error("the groundtruth-vs-IMU clock offset is outside +-" + std::to_string(1e3 * max_delay_s) +
                         " ms: is the IMU the one recorded along this groundtruth?");
  }
  const double a = costs[best - 1], b = costs[best], c = costs[best + 1];
  const double denominator = a - 2.0 * b + c;
  const double vertex = denominator > 0.0 ? 0.5 * (a - c) / denominator : 0.0;
  return (best - steps + vertex) * kStep;
}

StatusOr<SimulatedSequence> SimulateHybrid(Scenario scenario, const HybridImuOptions& options, HybridReport* report) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (scenario.trajectory.type != TrajectoryType::kGroundTruth) {
    return Status::Error(
        "imu_from: needs a groundtruth trajectory (scenario trajectory.type groundtruth or --trajectory)");
  }
  const std::string& groundtruth_path = scenario.trajectory.groundtruth_path;
  StatusOr<io::Trajectory> poses = io::ReadTrajectory(groundtruth_path);
  if (!poses.ok()) return poses.status();
  if (poses->size() < 2) return Status::Error(groundtruth_path + ": fewer than 2 poses");
  StatusOr<std::vector<io::ImuRecord>> records = io::ReadImuCsv(options.imu_path);
  if (!records.ok()) return records.status();
  RecordedImu recorded;
  recorded.records = std::move(records).value();
  recorded.biases = ReadBiases(groundtruth_path);
  if (recorded.records.size() < 2) return Status::Error(options.imu_path + ": fewer than 2 samples");

  // The clock offset and the check that the IMU flew this groundtruth, on the groundtruth's spline.
  SplineFitOptions& spline = scenario.trajectory.spline;
  const double requested_duration_s = spline.duration_s;
  spline.knot_spacing_s = MedianInterval(*poses);
  spline.duration_s = SplineDuration(*poses, spline, requested_duration_s, recorded, options, scenario.imu.rate_hz);
  TimestampNs groundtruth_origin_ns = 0;
  StatusOr<std::unique_ptr<Trajectory>> fitted = FitSplineTrajectory(*poses, spline, &groundtruth_origin_ns);
  if (!fitted.ok()) return Status::Error(groundtruth_path + ": " + fitted.status().message());
  std::shared_ptr<const Trajectory> trajectory(std::move(fitted).value());
  StatusOr<double> delay =
      EstimateGroundtruthDelay(*trajectory, groundtruth_origin_ns, recorded, options.window_s, options.max_delay_s);
  if (!delay.ok())
    return Status::Error(options.imu_path + " with " + groundtruth_path + ": " + delay.status().message());
  const GyroAgreement groundtruth_agreement =
      MeasureGyroAgreement(*trajectory, groundtruth_origin_ns - SecondsToNs(*delay), recorded, options.window_s);
  if (!(groundtruth_agreement.median_deg <= options.max_median_error_deg)) {
    return Status::Error(
        options.imu_path + " with " + groundtruth_path + ": the gyro disagrees with the groundtruth's " +
        "rotation by " + std::to_string(groundtruth_agreement.median_deg) + " deg median over " +
        std::to_string(options.window_s) + " s windows (limit " + std::to_string(options.max_median_error_deg) +
        "): is the IMU the one recorded along this groundtruth?");
  }

  if (options.fuse_imu) {
    StatusOr<std::shared_ptr<const Trajectory>> fused = FusedSpline(
        *poses, recorded, *delay, options, requested_duration_s, scenario.imu.rate_hz, &spline, &groundtruth_origin_ns);
    if (!fused.ok())
      return Status::Error(options.imu_path + " with " + groundtruth_path + ": " + fused.status().message());
    trajectory = std::move(fused).value();
  }
  scenario.time_origin_ns = groundtruth_origin_ns - SecondsToNs(*delay);
  StatusOr<SimulatedSequence> sequence = SimulateFeatures(scenario, trajectory, &recorded);
  if (!sequence.ok()) return Status::Error(options.imu_path + ": " + sequence.status().message());

  if (report != nullptr) {
    report->fused = options.fuse_imu;
    report->knot_spacing_s = spline.knot_spacing_s;
    report->groundtruth_delay_s = *delay;
    report->agreement =
        MeasureGyroAgreement(*sequence->trajectory, sequence->time_origin_ns, recorded, options.window_s);
    report->accel_agreement =
        MeasureAccelAgreement(*sequence->trajectory, sequence->time_origin_ns, recorded, options.accel_window_s);
    report->imu_samples = static_cast<int>(sequence->imu.size());
  }
  return sequence;
}

}  // namespace vio::sim
