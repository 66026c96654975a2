// vio_estimator_bench: the sliding-window estimator alone on a feature-level simulated sequence,
// started from a truth-derived hand-off with a perturbed extrinsic and time offset. Reports the
// per-solve and marginalization timings, ATE, calibration errors and peak memory.
//
//   vio_estimator_bench --seconds 60 --out DIR [--scenario huang_circle|euroc_room]
//                       [--groundtruth FILE] [--td_ms 30] [--config FILE]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "sim_run.h"
#include "vio/core/stats.h"
#include "vio/io/json.h"
#include "vio/io/options_pipeline.h"
#include "vio/io/process.h"

DEFINE_string(scenario, "huang_circle", "huang_circle | euroc_room");
DEFINE_string(groundtruth, "", "euroc_room: TUM or EuRoC groundtruth file driving the motion");
DEFINE_double(seconds, 60.0, "sequence length (s); huang_circle runs one lap per 20 s");
DEFINE_double(td_ms, 30.0, "true camera-IMU time offset (ms)");
DEFINE_int32(features, 150, "simulated features per frame (cap)");
DEFINE_double(pixel_noise, 1.0, "feature noise std (px)");
DEFINE_double(td_error_ms, 20.0, "hand-off td error (ms)");
DEFINE_double(rotation_error_deg, 2.0, "hand-off extrinsic rotation error (deg)");
DEFINE_double(translation_error_m, 0.05, "hand-off extrinsic translation error (m)");
DEFINE_string(config, "", "YAML with a backend: section (default: code defaults)");
DEFINE_uint64(seed, 3, "simulation seed");
DEFINE_string(out, "", "output folder (frames.csv, summary.json)");

namespace vio {
namespace {

StatusOr<sim::Scenario> MakeScenario() {
  const double td = FLAGS_td_ms * 1e-3;
  sim::Scenario s;
  if (FLAGS_scenario == "huang_circle") {
    s = sim::HuangCircleScenario(td, FLAGS_seed);
    s.trajectory.circle.duration_s = FLAGS_seconds;
    s.trajectory.circle.laps = FLAGS_seconds / 20.0;
  } else if (FLAGS_scenario == "euroc_room") {
    if (FLAGS_groundtruth.empty()) return Status::Error("--scenario euroc_room needs --groundtruth FILE");
    s = sim::EurocRoomScenario(FLAGS_groundtruth, td, FLAGS_seed);
  } else {
    return Status::Error("--scenario must be huang_circle or euroc_room, got '" + FLAGS_scenario + "'");
  }
  s.features.max_per_frame = FLAGS_features;
  s.features.pixel_noise_sigma = FLAGS_pixel_noise;
  return s;
}

int Main() {
  if (FLAGS_out.empty()) {
    LOG(ERROR) << "--out DIR is required";
    return 1;
  }
  std::filesystem::create_directories(FLAGS_out);
  StatusOr<PipelineOptions> options = io::LoadPipelineOptions(FLAGS_config);
  if (!options.ok()) {
    LOG(ERROR) << options.status().message();
    return 1;
  }
  StatusOr<sim::Scenario> scenario = MakeScenario();
  if (!scenario.ok()) {
    LOG(ERROR) << scenario.status().message();
    return 1;
  }
  const auto sim_start = std::chrono::steady_clock::now();
  StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(*scenario);
  if (!seq.ok()) {
    LOG(ERROR) << seq.status().message();
    return 1;
  }
  const std::vector<TrackedFrame> frames = estimator_bench::TrackedFrames(*seq);
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sim_start).count();
  const double rss_after_sim = io::PeakRssMb();

  EstimatorSensors sensors;
  sensors.cameras = {seq->truth.cameras[0]};
  sensors.imu_noise = seq->truth.imu.noise;
  StatusOr<SlidingWindowEstimator> estimator = SlidingWindowEstimator::Create(options->backend, sensors);
  if (!estimator.ok()) {
    LOG(ERROR) << estimator.status().message();
    return 1;
  }
  estimator_bench::SimRunOptions run_options;
  run_options.td_error_s = FLAGS_td_error_ms * 1e-3;
  run_options.extrinsic_rotation_error_deg = FLAGS_rotation_error_deg;
  run_options.extrinsic_translation_error_m = FLAGS_translation_error_m;
  const InitEstimate handoff = estimator_bench::TruthHandoff(*seq, frames, run_options);

  std::ofstream csv(FLAGS_out + "/frames.csv");
  csv << "t_cam,solve_ms,solve_cpu_ms,marginalization_ms,total_ms,iterations,landmarks,outliers,marginalization,td_err_"
         "ms,"
         "rot_err_deg,trans_err_m,pos_err_m,body_rot_err_deg\n";
  std::vector<double> rss_by_minute;
  double next_minute = handoff.keyframes.front().t_cam + 60.0;
  const Pose T_b_c_true = seq->truth.cameras[0].T_b_c;
  const double td_true = seq->truth.cameras[0].td;
  const auto run_start = std::chrono::steady_clock::now();
  const estimator_bench::SimRun run =
      estimator_bench::RunEstimator(&*estimator, *seq, frames, handoff, [&](const estimator_bench::SimRunFrame& f) {
        const EstimatorFrameOutput& o = f.output;
        csv << o.t_cam << ',' << o.solve_ms << ',' << o.solve_cpu_ms << ',' << o.marginalization_ms << ',' << o.total_ms
            << ',' << o.solver_iterations << ',' << o.num_landmarks << ',' << o.num_outliers_removed << ','
            << static_cast<int>(o.marginalization) << ',' << (o.td - td_true) * 1e3 << ','
            << estimator_bench::RotationErrorDeg(o.T_b_c, T_b_c_true) << ',' << (o.T_b_c.p() - T_b_c_true.p()).norm()
            << ',' << (o.T_w_b.p() - f.T_w_b_true.p()).norm() << ','
            << estimator_bench::RotationErrorDeg(o.T_w_b, f.T_w_b_true) << '\n';
        if (o.t_cam >= next_minute) {
          rss_by_minute.push_back(io::PeakRssMb());
          next_minute += 60.0;
        }
      });
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();

  std::vector<double> solve_ms, solve_cpu_ms, marg_ms, total_ms, landmarks;
  int oldest = 0, second_newest = 0;
  for (const auto& f : run.frames) {
    solve_ms.push_back(f.output.solve_ms);
    solve_cpu_ms.push_back(f.output.solve_cpu_ms);
    total_ms.push_back(f.output.total_ms);
    landmarks.push_back(f.output.num_landmarks);
    if (f.output.marginalization != MarginalizationKind::kNone) marg_ms.push_back(f.output.marginalization_ms);
    oldest += f.output.marginalization == MarginalizationKind::kOldest;
    second_newest += f.output.marginalization == MarginalizationKind::kSecondNewest;
  }
  const double sequence_s = run.frames.empty() ? 0.0 : run.frames.back().output.t_cam - handoff.keyframes.back().t_cam;
  io::Json summary = io::Json::Object();
  summary.Set("scenario", FLAGS_scenario)
      .Set("seconds", FLAGS_seconds)
      .Set("status", ToString(run.final_status))
      .Set("last_error", run.last_error)
      .Set("frames", static_cast<int64_t>(run.frames.size()))
      .Set("rejected_frames", run.rejected_frames)
      .Set("marginalized_oldest", oldest)
      .Set("marginalized_second_newest", second_newest)
      .Set("landmarks_median", Percentile(landmarks, 0.5))
      .Set("solve_ms_median", Percentile(solve_ms, 0.5))
      .Set("solve_ms_p99", Percentile(solve_ms, 0.99))
      .Set("solve_ms_max", Percentile(solve_ms, 1.0))
      .Set("solve_cpu_ms_median", Percentile(solve_cpu_ms, 0.5))
      .Set("solve_cpu_ms_p99", Percentile(solve_cpu_ms, 0.99))
      .Set("marginalization_ms_median", Percentile(marg_ms, 0.5))
      .Set("marginalization_ms_p99", Percentile(marg_ms, 0.99))
      .Set("frame_ms_median", Percentile(total_ms, 0.5))
      .Set("frame_ms_p99", Percentile(total_ms, 0.99))
      .Set("realtime_factor", run_s > 0.0 ? sequence_s / run_s : 0.0)
      .Set("ate_m", estimator_bench::AlignedAte(run.frames))
      .Set("simulation_s", sim_s)
      .Set("peak_rss_mb_after_simulation", rss_after_sim)
      .Set("peak_rss_mb", io::PeakRssMb())
      .Set("peak_rss_mb_by_minute", io::Json::Array(rss_by_minute));
  if (!run.frames.empty()) {
    const EstimatorFrameOutput& last = run.frames.back().output;
    summary.Set("td_err_ms", (last.td - td_true) * 1e3)
        .Set("extrinsic_rot_err_deg", estimator_bench::RotationErrorDeg(last.T_b_c, T_b_c_true))
        .Set("extrinsic_trans_err_m", (last.T_b_c.p() - T_b_c_true.p()).norm());
  }
  if (Status s = io::WriteJsonFile(FLAGS_out + "/summary.json", summary); !s.ok()) {
    LOG(ERROR) << s.message();
    return 1;
  }
  std::printf("%s\n", summary.Dump(2).c_str());
  return run.final_status == EstimatorStatus::kTracking ? 0 : 2;
}

}  // namespace
}  // namespace vio

int main(int argc, char** argv) {
  gflags::SetUsageMessage("vio_estimator_bench --seconds 60 --out DIR [--scenario huang_circle|euroc_room]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  return vio::Main();
}
