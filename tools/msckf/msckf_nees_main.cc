// msckf_nees: Monte-Carlo NEES of the MSCKF's IMU pose on Huang et al.'s simulated circle at
// feature level. Each run draws its own noise (simulator seed) and its hand-off errors from the
// covariance the hand-off reports (velocity, tilt, biases, extrinsic, td), so that the filter's
// prior is consistent; the pose NEES e^T P^-1 e, e = [Log(R_est^T R_true), p_true - p_est]
// (vio/msckf/state.h), is averaged over the runs per frame and compared with the two-sided 95 %
// band of chi-square(6 N) / N.
//
//   msckf_nees --runs 20 --seconds 20 --out DIR [--first_seed 1] [--first_estimate_jacobians=false]
//   .venv/batch/bin/python tools/msckf/plot_nees.py DIR/nees.csv DIR/nees.png
//
// Writes DIR/nees.csv (frame, t_s, mean_nees, lower, upper, runs) and DIR/summary.json.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "sim_run.h"
#include "vio/core/draw_vector.h"
#include "vio/core/so3.h"
#include "vio/core/stats.h"
#include "vio/msckf/msckf.h"
#include "vio/msckf/update.h"

DEFINE_int32(runs, 20, "Monte-Carlo runs (one simulator seed each)");
DEFINE_uint64(first_seed, 1, "seed of the first run");
DEFINE_double(seconds, 20.0, "sequence length (s); one lap of the circle per 20 s");
DEFINE_int32(features, 150, "simulated features per frame (cap)");
DEFINE_bool(first_estimate_jacobians, true, "MsckfOptions::first_estimate_jacobians");
DEFINE_bool(estimate_intrinsics, false, "MsckfOptions::estimate_intrinsics");
DEFINE_string(out, "", "output folder");

namespace vio {
namespace {

// Hand-off uncertainty the errors are drawn from (and which the hand-off reports).
constexpr double kVelocitySigma = 0.05;        // m/s
constexpr double kTiltSigmaDeg = 0.3;          // roll, pitch
constexpr double kGyroBiasSigma = 0.002;       // rad/s
constexpr double kAccelBiasSigma = 0.03;       // m/s^2
constexpr double kExtrinsicRotSigmaDeg = 0.5;  // deg
constexpr double kExtrinsicTransSigma = 0.01;  // m
constexpr double kTdSigma = 0.002;             // s
constexpr double kTrueTd = 0.03;               // s
constexpr double kNeesProbability = 0.95;

/// Three draws of N(0, sigma^2) from a distribution of their own.
Eigen::Vector3d Draw(std::mt19937_64* rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return DrawVector<3>(n, *rng);
}

/// The truth hand-off with errors drawn from its reported covariance.
InitEstimate DrawHandoff(const sim::SimulatedSequence& seq, const std::vector<TrackedFrame>& frames, uint64_t seed,
                         MsckfOptions* options) {
  estimator_bench::SimRunOptions o;
  o.extrinsic_rotation_error_deg = 0.0;
  o.extrinsic_translation_error_m = 0.0;
  o.td_error_s = 0.0;
  o.point_noise_m = 0.0;
  InitEstimate e = estimator_bench::TruthHandoff(seq, frames, o);
  std::mt19937_64 rng(seed * 7919 + 17);
  std::normal_distribution<double> n(0.0, 1.0);
  const double rot_sigma = kExtrinsicRotSigmaDeg * M_PI / 180.0;
  const Eigen::Vector3d dp_b_c = Draw(&rng, kExtrinsicTransSigma);
  const Eigen::Vector3d dtheta_b_c = Draw(&rng, rot_sigma);
  e.T_b_c = Pose(e.T_b_c.q() * so3::ExpQuaternion(dtheta_b_c), e.T_b_c.p() + dp_b_c);
  e.R_b_c_covariance = Eigen::Matrix3d::Identity() * rot_sigma * rot_sigma;
  e.p_b_c_covariance = Eigen::Matrix3d::Identity() * kExtrinsicTransSigma * kExtrinsicTransSigma;
  // The keyframes were taken at the true td; the drawn td moves only the filter's clock guess.
  e.td += kTdSigma * n(rng);
  e.td_variance = kTdSigma * kTdSigma;
  e.bg += Draw(&rng, kGyroBiasSigma);
  e.ba += Draw(&rng, kAccelBiasSigma);
  e.bg_covariance = Eigen::Matrix3d::Identity() * kGyroBiasSigma * kGyroBiasSigma;
  e.ba_covariance = Eigen::Matrix3d::Identity() * kAccelBiasSigma * kAccelBiasSigma;
  const double tilt = kTiltSigmaDeg * M_PI / 180.0;
  const Eigen::Vector2d tilt_xy = tilt * DrawVector<2>(n, rng);
  const Eigen::Vector3d tilt_error(tilt_xy.x(), tilt_xy.y(), 0.0);
  const Eigen::Vector3d v_error = Draw(&rng, kVelocitySigma);
  for (KeyframeState& kf : e.keyframes) {
    kf.T_w_b = Pose(so3::ExpQuaternion(tilt_error) * kf.T_w_b.q(), kf.T_w_b.p());
    kf.v_w_b += v_error;
  }
  options->initial_tilt_sigma_deg = kTiltSigmaDeg;
  options->initial_velocity_sigma_m_s = kVelocitySigma;
  return e;
}

struct RunNees {
  std::vector<double> t;
  std::vector<double> nees;
  std::vector<double> cpu_ms;  ///< processor time of each filter step
  bool tracking = false;
};

RunNees Run(uint64_t seed, const MsckfOptions& base_options) {
  sim::Scenario scenario = sim::HuangCircleScenario(kTrueTd, seed);
  scenario.trajectory.circle.duration_s = FLAGS_seconds;
  scenario.trajectory.circle.laps = FLAGS_seconds / 20.0;
  scenario.features.max_per_frame = FLAGS_features;
  StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario);
  CHECK(seq.ok()) << seq.status().message();
  const std::vector<TrackedFrame> frames = sim::ToTrackedFrames(*seq, 0, sim::PixelSource::kNoisy);
  MsckfOptions options = base_options;
  const InitEstimate handoff = DrawHandoff(*seq, frames, seed, &options);
  MsckfSensors sensors;
  sensors.cameras = {seq->truth.cameras[0]};
  sensors.imu_noise = seq->truth.imu.noise;
  StatusOr<MsckfEstimator> filter = MsckfEstimator::Create(options, sensors);
  CHECK(filter.ok()) << filter.status().message();
  RunNees out;
  const estimator_bench::SimRun run =
      estimator_bench::RunEstimator(&*filter, *seq, frames, handoff, [&](const estimator_bench::SimRunFrame& f) {
        const MsckfSnapshot s = *filter->Snapshot();
        Eigen::Matrix<double, 6, 1> e;
        e << so3::Log(s.T_w_b.q().conjugate() * f.T_w_b_true.q()), f.T_w_b_true.p() - s.T_w_b.p();
        out.t.push_back(f.output.t_cam);
        out.cpu_ms.push_back(f.output.solve_cpu_ms);
        out.nees.push_back(e.dot(s.pose_covariance.ldlt().solve(e)));
      });
  out.tracking = run.final_status == EstimatorStatus::kTracking;
  if (!out.tracking) LOG(WARNING) << "seed " << seed << ": " << run.last_error;
  return out;
}

int Main() {
  if (FLAGS_out.empty() || FLAGS_runs < 1) {
    std::fprintf(stderr, "msckf_nees: --out is required and --runs must be >= 1\n");
    return 1;
  }
  std::filesystem::create_directories(FLAGS_out);
  MsckfOptions options;
  options.first_estimate_jacobians = FLAGS_first_estimate_jacobians;
  options.estimate_intrinsics = FLAGS_estimate_intrinsics;
  std::vector<RunNees> runs;
  for (int r = 0; r < FLAGS_runs; ++r) {
    runs.push_back(Run(FLAGS_first_seed + r, options));
    std::fprintf(stderr, "run %d/%d: %zu frames, %s\n", r + 1, FLAGS_runs, runs.back().nees.size(),
                 runs.back().tracking ? "tracking" : "failed");
  }
  size_t frames = runs.front().nees.size();
  for (const RunNees& r : runs) frames = std::min(frames, r.nees.size());
  const int n = FLAGS_runs;
  const double lower = msckf::ChiSquareQuantile(0.5 * (1.0 - kNeesProbability), 6 * n) / n;
  const double upper = msckf::ChiSquareQuantile(0.5 * (1.0 + kNeesProbability), 6 * n) / n;
  std::ofstream csv(FLAGS_out + "/nees.csv");
  csv << "frame,t_s,mean_nees,lower,upper,runs\n";
  int inside = 0;
  int above = 0;
  double sum = 0.0;
  for (size_t k = 0; k < frames; ++k) {
    double mean = 0.0;
    for (const RunNees& r : runs) mean += r.nees[k] / n;
    inside += mean >= lower && mean <= upper;
    above += mean > upper;
    sum += mean;
    csv << k << ',' << runs.front().t[k] - runs.front().t.front() << ',' << mean << ',' << lower << ',' << upper << ','
        << n << '\n';
  }
  int failed = 0;
  std::vector<double> cpu_ms;
  for (const RunNees& r : runs) {
    failed += !r.tracking;
    cpu_ms.insert(cpu_ms.end(), r.cpu_ms.begin(), r.cpu_ms.end());
  }
  const double cpu_median = Median(cpu_ms);
  const double cpu_p99 = Percentile(cpu_ms, 0.99);
  std::ofstream json(FLAGS_out + "/summary.json");
  json << "{\n  \"runs\": " << n << ",\n  \"failed_runs\": " << failed << ",\n  \"frames\": " << frames
       << ",\n  \"first_estimate_jacobians\": " << (FLAGS_first_estimate_jacobians ? "true" : "false")
       << ",\n  \"band_95\": [" << lower << ", " << upper
       << "],\n  \"fraction_inside\": " << static_cast<double>(inside) / frames
       << ",\n  \"fraction_above\": " << static_cast<double>(above) / frames << ",\n  \"mean_nees\": " << sum / frames
       << ",\n  \"filter_cpu_ms_median\": " << cpu_median << ",\n  \"filter_cpu_ms_p99\": " << cpu_p99 << "\n}\n";
  std::printf(
      "%d runs (%d failed), %zu frames: mean pose NEES %.2f (dof 6), 95 %% band [%.2f, %.2f], inside %.1f %% "
      "of the frames, above %.1f %%; filter step %.2f ms median, %.2f ms p99 processor time\n",
      n, failed, frames, sum / frames, lower, upper, 100.0 * inside / frames, 100.0 * above / frames, cpu_median,
      cpu_p99);
  return 0;
}

}  // namespace
}  // namespace vio

int main(int argc, char** argv) {
  gflags::SetUsageMessage("Monte-Carlo NEES of the MSCKF's IMU pose on the feature-level simulator");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  return vio::Main();
}
