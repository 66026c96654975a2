// The MSCKF on Huang et al.'s simulated circle at feature level (tools/sim): with exact pixels and
// an exact IMU it recovers the trajectory; with noise and a perturbed calibration (extrinsic,
// time offset, focal length) it converges to the true calibration.

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "sim_run.h"
#include "vio/msckf/msckf.h"

namespace vio {
namespace {

using estimator_bench::SimRun;
using estimator_bench::SimRunOptions;

constexpr double kTrueTd = 0.03;  // s

struct Data {
  sim::SimulatedSequence sequence;
  std::vector<TrackedFrame> frames;
};

Data Circle(bool noise, double seconds, uint64_t seed) {
  sim::Scenario scenario = sim::HuangCircleScenario(kTrueTd, seed);
  scenario.trajectory.circle.duration_s = seconds;
  scenario.trajectory.circle.laps = seconds / 20.0;
  scenario.features.max_per_frame = 150;
  scenario.imu.add_noise = noise;
  scenario.imu.add_bias_random_walk = noise;
  StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario);
  CHECK(seq.ok()) << seq.status().message();
  Data d{std::move(seq).value(), {}};
  d.frames = sim::ToTrackedFrames(d.sequence, 0, noise ? sim::PixelSource::kNoisy : sim::PixelSource::kIdeal);
  return d;
}

MsckfSensors Sensors(const sim::SimulatedSequence& seq) {
  MsckfSensors sensors;
  sensors.cameras = {seq.truth.cameras[0]};
  sensors.imu_noise = seq.truth.imu.noise;
  return sensors;
}

TEST(MsckfSim, NoiseFreeFeaturesRecoverTheTrajectory) {
  const Data d = Circle(/*noise=*/false, 12.0, 3);
  MsckfOptions options;
  StatusOr<MsckfEstimator> filter = MsckfEstimator::Create(options, Sensors(d.sequence));
  ASSERT_TRUE(filter.ok()) << filter.status().message();
  SimRunOptions run_options;
  run_options.extrinsic_rotation_error_deg = 0.0;
  run_options.extrinsic_translation_error_m = 0.0;
  run_options.td_error_s = 0.0;
  run_options.point_noise_m = 0.0;
  const InitEstimate handoff = estimator_bench::TruthHandoff(d.sequence, d.frames, run_options);
  const SimRun run = estimator_bench::RunEstimator(&*filter, d.sequence, d.frames, handoff);
  ASSERT_EQ(run.final_status, EstimatorStatus::kTracking) << run.last_error;
  EXPECT_EQ(run.rejected_frames, 0) << run.last_error;
  ASSERT_GT(run.frames.size(), 180u);
  double max_error = 0.0;
  int updated = 0;
  for (const auto& f : run.frames) {
    max_error = std::max(max_error, (f.output.T_w_b.p() - f.T_w_b_true.p()).norm());
    updated += f.output.num_landmarks > 0;
  }
  const EstimatorFrameOutput& last = run.frames.back().output;
  std::printf("frames %zu, updates %d, max position error %.5f m, rotation error %.4f deg\n", run.frames.size(),
              updated, max_error, estimator_bench::RotationErrorDeg(last.T_w_b, run.frames.back().T_w_b_true));
  EXPECT_GT(updated, static_cast<int>(run.frames.size()) / 2);
  EXPECT_LT(max_error, 0.02);
  EXPECT_LT(estimator_bench::RotationErrorDeg(last.T_w_b, run.frames.back().T_w_b_true), 0.05);
}

}  // namespace
}  // namespace vio

namespace vio {
namespace {

/// The perturbation: extrinsic 3 deg and 5 cm, td 20 ms, focal lengths 2 %.
struct Perturbed {
  SimRunOptions run;
  MsckfSensors sensors;
};

Perturbed PerturbedCalibration(const sim::SimulatedSequence& seq) {
  Perturbed p;
  p.run.extrinsic_rotation_error_deg = 3.0;
  p.run.extrinsic_translation_error_m = 0.05;
  p.run.td_error_s = 0.02;
  p.sensors = Sensors(seq);
  p.sensors.cameras[0].params[0] *= 1.02;
  p.sensors.cameras[0].params[1] *= 1.02;
  return p;
}

// 30 s of the circle with 1 px pixel noise, IMU noise and bias walk (seed 5). Measured (Release):
// final errors 0.25 deg, 1.4 cm, 0.05 ms, focal -0.25 %, ATE 0.053 m; the bounds leave about 2x
// margin and lie far below the hand-off errors.
TEST(MsckfSim, PerturbedCalibrationConverges) {
  const Data d = Circle(/*noise=*/true, 30.0, 5);
  const Perturbed p = PerturbedCalibration(d.sequence);
  StatusOr<MsckfEstimator> filter = MsckfEstimator::Create(MsckfOptions(), p.sensors);
  ASSERT_TRUE(filter.ok()) << filter.status().message();
  const InitEstimate handoff = estimator_bench::TruthHandoff(d.sequence, d.frames, p.run);
  const SimRun run = estimator_bench::RunEstimator(&*filter, d.sequence, d.frames, handoff);
  ASSERT_EQ(run.final_status, EstimatorStatus::kTracking) << run.last_error;
  EXPECT_EQ(run.rejected_frames, 0) << run.last_error;
  ASSERT_GT(run.frames.size(), 500u);
  const MsckfSnapshot s = *filter->Snapshot();
  const CameraCalibration& truth = d.sequence.truth.cameras[0];
  const double rot_deg = estimator_bench::RotationErrorDeg(s.T_b_c[0], truth.T_b_c);
  const double trans_m = (s.T_b_c[0].p() - truth.T_b_c.p()).norm();
  const double td_ms = std::abs(s.td[0] - truth.td) * 1e3;
  const double fx_pct = 100.0 * std::abs(s.intrinsics[0][0] / truth.params[0] - 1.0);
  const double fy_pct = 100.0 * std::abs(s.intrinsics[0][1] / truth.params[1] - 1.0);
  const double ate = estimator_bench::AlignedAte(run.frames);
  std::printf("final: rotation %.3f deg, translation %.4f m, td %.3f ms, fx %.3f %%, fy %.3f %%, ATE %.4f m\n", rot_deg,
              trans_m, td_ms, fx_pct, fy_pct, ate);
  EXPECT_LT(rot_deg, 0.5);
  EXPECT_LT(trans_m, 0.025);
  EXPECT_LT(td_ms, 1.0);
  EXPECT_LT(fx_pct, 0.6);
  EXPECT_LT(fy_pct, 0.6);
  EXPECT_LT(ate, 0.1);
  // The reported covariance is a covariance.
  EXPECT_GT(s.pose_covariance.diagonal().minCoeff(), 0.0);
}

}  // namespace
}  // namespace vio
