// The sliding-window estimator on Huang et al.'s simulated circle (feature level, 1 px noise,
// IMU noise and bias random walk): from a hand-off with a wrong extrinsic and time offset it
// tracks the trajectory and recovers the calibration.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sim_circle.h"

namespace vio {
namespace {

using estimator_bench::SimRun;
using estimator_bench::SimRunOptions;

const estimator_test::CircleData& Circle() { return estimator_test::SimulatedCircle(/*seed=*/3); }

EstimatorSensors Sensors(const sim::SimulatedSequence& seq) {
  EstimatorSensors sensors;
  sensors.cameras = {seq.truth.cameras[0]};
  sensors.imu_noise = seq.truth.imu.noise;
  return sensors;
}

SimRun RunCircle(const BackendOptions& options, const SimRunOptions& run_options = {}) {
  const estimator_test::CircleData& d = Circle();
  StatusOr<SlidingWindowEstimator> estimator = SlidingWindowEstimator::Create(options, Sensors(d.sequence));
  CHECK(estimator.ok()) << estimator.status().message();
  const InitEstimate handoff = estimator_bench::TruthHandoff(d.sequence, d.frames, run_options);
  return estimator_bench::RunEstimator(&*estimator, d.sequence, d.frames, handoff);
}

// Hand-off errors: extrinsic 2 deg and 5 cm, time offset 20 ms (SimRunOptions defaults).
// Measured (seed 3, Release, deterministic options): ATE 0.0205 m, td error 0.19 ms, rotation
// 0.10 deg, translation 1.6 cm; the bounds leave 1.5-8x margin and stay far below the hand-off
// errors. (Over seeds 3-10 the ATE is 0.021-0.063 m, mean 0.035 m; extrinsic translation 0.8-2.6 cm.)
TEST(EstimatorSim, RecoversExtrinsicAndTimeOffset) {
  const SimRun run = RunCircle(estimator_bench::DeterministicOptions());
  ASSERT_EQ(run.final_status, EstimatorStatus::kTracking) << run.last_error;
  EXPECT_EQ(run.rejected_frames, 0) << run.last_error;
  ASSERT_GT(run.frames.size(), 300u);
  const CameraEstimate& last = run.frames.back().output.camera0();
  const double ate = estimator_bench::AlignedAte(run.frames);
  const double td_err_ms = std::abs(last.td - run.td_true) * 1e3;
  const double rot_err_deg = estimator_bench::RotationErrorDeg(last.T_b_c, run.T_b_c_true);
  const double trans_err_m = (last.T_b_c.p() - run.T_b_c_true.p()).norm();
  std::printf("frames %zu ATE %.4f m td err %.3f ms rot err %.3f deg trans err %.4f m\n", run.frames.size(), ate,
              td_err_ms, rot_err_deg, trans_err_m);
  EXPECT_LT(ate, 0.04);
  EXPECT_LT(td_err_ms, 1.5);
  EXPECT_LT(rot_err_deg, 0.3);
  EXPECT_LT(trans_err_m, 0.025);

  // Both marginalization branches ran, the window stayed bounded and every output is finite.
  int oldest = 0, second_newest = 0;
  for (const auto& f : run.frames) {
    oldest += f.output.marginalization == MarginalizationKind::kOldest;
    second_newest += f.output.marginalization == MarginalizationKind::kSecondNewest;
    ASSERT_TRUE(f.output.T_w_b.p().allFinite() && f.output.v_w_b.allFinite() && std::isfinite(f.output.camera0().td));
    EXPECT_LE(f.output.num_landmarks, BackendOptions().estimator.max_landmarks);
  }
  EXPECT_GT(oldest, 100);
  EXPECT_GT(second_newest, 10);
  // The hand-off's states are true and no measurement observes the world yaw or position: the
  // window must not wander along them. Measured: heading error 90th percentile 0.30 deg (1.01 deg
  // with the oldest state's position and yaw left free in the solves).
  std::vector<double> heading_err_deg;
  for (const auto& f : run.frames) {
    const Eigen::Matrix3d R_err =
        f.output.T_w_b.q().toRotationMatrix() * f.T_w_b_true.q().toRotationMatrix().transpose();
    heading_err_deg.push_back(std::abs(std::atan2(R_err(1, 0), R_err(0, 0))) * 180.0 / M_PI);
  }
  std::sort(heading_err_deg.begin(), heading_err_deg.end());
  const double heading_p90 = heading_err_deg[heading_err_deg.size() * 9 / 10];
  std::printf("heading error p90 %.3f deg\n", heading_p90);
  EXPECT_LT(heading_p90, 0.7);

  // Over the last quarter the calibration has settled: no frame far from the truth.
  for (size_t k = 3 * run.frames.size() / 4; k < run.frames.size(); ++k) {
    EXPECT_LT(std::abs(run.frames[k].output.camera0().td - run.td_true), 3e-3) << k;
  }
}

}  // namespace
}  // namespace vio
