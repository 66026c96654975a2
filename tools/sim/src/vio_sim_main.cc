// vio_sim: writes a simulated EuRoC ASL sequence (images, IMU, ground truth, truth.yaml, features).
//
//   vio_sim --scenario configs/sim/huang_circle.yaml --out /tmp/huang [--td_ms 50] [--seed 3]
//   vio_sim --scenario configs/sim/euroc_room.yaml --out /tmp/v101 --trajectory gt.txt --start_s 10 --duration_s 30
//   vio_sim --scenario configs/sim/euroc_room_realistic.yaml --out /tmp/v101_real_imu
//           --trajectory mav0/state_groundtruth_estimate0/data.csv --imu_from mav0/imu0/data.csv
//
// Paths given on the command line are relative to the working directory; paths inside the scenario
// file are relative to the scenario file.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "vio/sim/imu_residuals.h"
#include "vio/sim/output.h"
#include "vio/sim/recorded_imu.h"
#include "vio/sim/scenario_yaml.h"
#include "vio/sim/simulator.h"

DEFINE_string(scenario, "", "Scenario YAML (configs/sim/*.yaml).");
DEFINE_string(out, "", "Output folder; mav0/ is created inside.");
DEFINE_string(trajectory, "", "Groundtruth file (TUM or EuRoC CSV) driving the motion; overrides the scenario's.");
DEFINE_double(start_s, 0.0, "Groundtruth trajectories: seconds skipped after the file's first pose.");
DEFINE_double(duration_s, 0.0,
              "Sequence length in seconds (groundtruth: 0 = to the end; parametric: replaces the trajectory's "
              "duration, the circle keeping its speed).");
DEFINE_double(knot_spacing_s, 0.0,
              "Groundtruth trajectories: spline knot spacing (s) in place of the scenario's; not with --imu_from, "
              "which sets it from the groundtruth's pose interval.");
DEFINE_double(td_ms, 0.0,
              "True time offset of camera 0 in ms: an image stamped t_cam was exposed at IMU time t_cam + td.");
DEFINE_uint64(seed, 1, "Random seed (noise, landmarks, texture).");
DEFINE_bool(features_only, false, "Write IMU, ground truth, truth.yaml and feature observations, no images.");
DEFINE_int32(png_compression, 1, "PNG zlib level 0-9.");
DEFINE_bool(imu_residuals, false,
            "Also print the IMU's error statistics against the true motion (vio/sim/imu_residuals.h): std per "
            "axis, open-loop integration error over 0.1 and 1 s, variance per frequency band.");
DEFINE_string(imu_from, "",
              "Hybrid sequence: a real EuRoC imu0/data.csv recorded along the groundtruth --trajectory replaces "
              "the simulated IMU over the rendered span (the motion fused with it between the groundtruth's poses, "
              "its biases as the truth, everything written on the IMU's clock; see vio/sim/recorded_imu.h).");
DEFINE_bool(fuse_imu, true,
            "With --imu_from: render along the groundtruth fused with the IMU (vio/sim/groundtruth_fusion.h); "
            "false: along the groundtruth's own spline (knots at its interval), which --imu_residuals needs.");

namespace {

bool IsSet(const char* flag) { return !gflags::GetCommandLineFlagInfoOrDie(flag).is_default; }

vio::Status ApplyOverrides(vio::sim::Scenario* scenario) {
  using vio::sim::TrajectoryType;
  vio::sim::TrajectoryOptions& t = scenario->trajectory;
  if (IsSet("trajectory")) {
    t.type = TrajectoryType::kGroundTruth;
    t.groundtruth_path = FLAGS_trajectory;
  }
  if (IsSet("start_s")) {
    if (t.type != TrajectoryType::kGroundTruth)
      return vio::Status::Error("--start_s: only for groundtruth trajectories");
    t.spline.start_s = FLAGS_start_s;
  }
  if (IsSet("duration_s")) {
    if (!(FLAGS_duration_s > 0.0) && t.type != TrajectoryType::kGroundTruth) {
      return vio::Status::Error("--duration_s: must be > 0");
    }
    switch (t.type) {
      case TrajectoryType::kGroundTruth: t.spline.duration_s = FLAGS_duration_s; break;
      case TrajectoryType::kHuangCircle:
        t.circle.laps *= FLAGS_duration_s / t.circle.duration_s;
        t.circle.duration_s = FLAGS_duration_s;
        break;
      case TrajectoryType::kRichRotation: t.rich_rotation.duration_s = FLAGS_duration_s; break;
    }
  }
  if (IsSet("knot_spacing_s")) {
    if (t.type != TrajectoryType::kGroundTruth)
      return vio::Status::Error("--knot_spacing_s: only for groundtruth trajectories");
    if (IsSet("imu_from"))
      return vio::Status::Error("--knot_spacing_s: --imu_from sets it from the groundtruth's and the IMU's rates");
    t.spline.knot_spacing_s = FLAGS_knot_spacing_s;
  }
  if (IsSet("fuse_imu") && !IsSet("imu_from")) return vio::Status::Error("--fuse_imu: only with --imu_from");
  if (FLAGS_imu_residuals && IsSet("imu_from") && FLAGS_fuse_imu) {
    return vio::Status::Error(
        "--imu_residuals with --imu_from measures the IMU against the groundtruth, which the fused motion "
        "follows: add --fuse_imu=false");
  }
  if (IsSet("td_ms")) scenario->cameras.at(0).calibration.td = FLAGS_td_ms * 1e-3;
  if (IsSet("seed")) scenario->seed = FLAGS_seed;
  return scenario->Validate();
}

vio::StatusOr<vio::sim::SimulatedSequence> Simulate(const vio::sim::Scenario& scenario,
                                                    vio::sim::HybridReport* hybrid) {
  if (FLAGS_imu_from.empty()) return vio::sim::SimulateFeatures(scenario);
  vio::sim::HybridImuOptions options;
  options.imu_path = FLAGS_imu_from;
  options.fuse_imu = FLAGS_fuse_imu;
  vio::StatusOr<vio::sim::SimulatedSequence> sequence = vio::sim::SimulateHybrid(scenario, options, hybrid);
  if (sequence.ok()) {
    LOG(INFO) << "real IMU from " << FLAGS_imu_from << ": " << hybrid->imu_samples << " samples, knots every "
              << hybrid->knot_spacing_s << " s, groundtruth stamps " << 1e3 * hybrid->groundtruth_delay_s
              << " ms late on the IMU clock (corrected), gyro vs rendered rotation over " << hybrid->agreement.windows
              << " windows: median " << hybrid->agreement.median_deg << " deg, max " << hybrid->agreement.max_deg
              << " deg; accelerometer vs rendered velocity change: median " << hybrid->accel_agreement.median_m_s
              << " m/s, max " << hybrid->accel_agreement.max_m_s << " m/s"
              << (hybrid->fused ? " (motion fused with the IMU)" : " (groundtruth spline alone)");
  }
  return sequence;
}

/// mav0/imu_from.yaml: where the IMU came from and how well it agrees with the rendered motion.
vio::Status WriteHybridReport(const std::string& out, const std::string& groundtruth_path,
                              const vio::sim::HybridReport& hybrid) {
  const std::string path = (std::filesystem::path(out) / "mav0" / "imu_from.yaml").string();
  std::ofstream f(path);
  f << "# Hybrid sequence (vio_sim --imu_from): real IMU, images rendered along the groundtruth\n"
       "# (fused_with_imu: fused with the IMU between its poses, vio/sim/groundtruth_fusion.h).\n"
       "# Every stamp is on the IMU's clock: groundtruth stamps were moved by -groundtruth_delay_ms, so\n"
       "# truth.yaml's td is the true one.\n";
  f << "imu_file: \"" << std::filesystem::absolute(FLAGS_imu_from).string() << "\"\n";
  f << "groundtruth_file: \"" << std::filesystem::absolute(groundtruth_path).string() << "\"\n";
  f << "fused_with_imu: " << (hybrid.fused ? "true" : "false") << "\n";
  f << "knot_spacing_s: " << hybrid.knot_spacing_s << "\n";
  f << "groundtruth_delay_ms: " << 1e3 * hybrid.groundtruth_delay_s << "\n";
  f << "imu_samples: " << hybrid.imu_samples << "\n";
  f << "gyro_agreement: {windows: " << hybrid.agreement.windows << ", median_deg: " << hybrid.agreement.median_deg
    << ", max_deg: " << hybrid.agreement.max_deg << ", rms_deg: " << hybrid.agreement.rms_deg << "}\n";
  f << "accel_agreement: {windows: " << hybrid.accel_agreement.windows
    << ", median_m_s: " << hybrid.accel_agreement.median_m_s << ", max_m_s: " << hybrid.accel_agreement.max_m_s
    << ", rms_m_s: " << hybrid.accel_agreement.rms_m_s << "}\n";
  if (!f) return vio::Status::Error(path + ": cannot write");
  return vio::Status::Ok();
}

void PrintSensor(const char* name, const vio::sim::SensorResidualStats& s, const vio::sim::ImuResidualOptions& o) {
  std::printf("%s: std per axis %.5f %.5f %.5f, mean %.5f %.5f %.5f; integrated error rms", name, s.std.x(), s.std.y(),
              s.std.z(), s.mean.x(), s.mean.y(), s.mean.z());
  for (size_t i = 0; i < s.integrated_rms.size(); ++i) {
    std::printf(" %.5f over %.1f s", s.integrated_rms[i], o.integration_windows_s[i]);
  }
  std::printf(" (white-noise equivalent %.3g /sqrt(Hz)); band std (all axes; x y z)", s.equivalent_density);
  for (size_t b = 0; b < s.band_variance.size(); ++b) {
    const Eigen::Vector3d axes = s.band_variance[b].cwiseSqrt();
    std::printf(" %.0f-%.0f Hz %.5f (%.5f %.5f %.5f)", o.band_edges_hz[b], o.band_edges_hz[b + 1],
                std::sqrt(s.band_variance[b].sum()), axes.x(), axes.y(), axes.z());
  }
  const Eigen::Vector3d above = vio::sim::SensorBandStd(s, o);
  std::printf("; std from %.0f Hz per axis %.5f %.5f %.5f\n", o.sensor_band_from_hz, above.x(), above.y(), above.z());
}

vio::Status PrintImuResiduals(const vio::sim::SimulatedSequence& sequence) {
  const vio::sim::ImuResidualOptions options;
  const vio::StatusOr<vio::sim::ImuResidualStats> stats = vio::sim::MeasureImuResiduals(sequence, options);
  if (!stats.ok()) return stats.status();
  std::printf("IMU residuals (measurement - ideal - true bias), %d samples at %.1f Hz:\n", stats->samples,
              stats->rate_hz);
  PrintSensor("gyro rad/s", stats->gyro, options);
  PrintSensor("accel m/s^2", stats->accel, options);
  return vio::Status::Ok();
}

int Run() {
  if (FLAGS_scenario.empty() || FLAGS_out.empty()) {
    LOG(ERROR) << "--scenario and --out are required (see --help)";
    return 2;
  }
  vio::StatusOr<vio::sim::Scenario> scenario = vio::sim::LoadScenario(FLAGS_scenario);
  if (!scenario.ok()) {
    LOG(ERROR) << scenario.status().message();
    return 1;
  }
  if (vio::Status s = ApplyOverrides(&*scenario); !s.ok()) {
    LOG(ERROR) << s.message();
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  vio::sim::HybridReport hybrid;
  vio::StatusOr<vio::sim::SimulatedSequence> sequence = Simulate(*scenario, &hybrid);
  if (!sequence.ok()) {
    LOG(ERROR) << sequence.status().message();
    return 1;
  }
  LOG(INFO) << "simulated " << sequence->trajectory->duration() << " s: " << sequence->imu.size() << " IMU samples, "
            << sequence->frames.size() << " frames, " << sequence->landmarks.size() << " landmarks";
  vio::sim::WriteOptions options;
  options.images = !FLAGS_features_only;
  options.png_compression = FLAGS_png_compression;
  options.render = scenario->render;
  if (vio::Status s = vio::sim::WriteSequence(FLAGS_out, *sequence, options); !s.ok()) {
    LOG(ERROR) << s.message();
    return 1;
  }
  if (FLAGS_imu_residuals) {
    if (vio::Status s = PrintImuResiduals(*sequence); !s.ok()) {
      LOG(ERROR) << s.message();
      return 1;
    }
  }
  if (!FLAGS_imu_from.empty()) {
    if (vio::Status s = WriteHybridReport(FLAGS_out, scenario->trajectory.groundtruth_path, hybrid); !s.ok()) {
      LOG(ERROR) << s.message();
      return 1;
    }
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  LOG(INFO) << "done in " << elapsed << " s";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage(
      "vio_sim --scenario FILE --out DIR [--trajectory FILE] [--start_s S] [--duration_s S] "
      "[--td_ms MS] [--seed N] [--features_only] [--imu_from IMU_CSV]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  return Run();
}
