// Calibration blocks the options fix stay exactly at the hand-off values, while the rest is
// still estimated (Huang et al.'s simulated circle, feature level).

#include <cmath>

#include <gtest/gtest.h>

#include "sim_run.h"

namespace vio {
namespace {

using estimator_bench::SimRun;

SimRun RunShortCircle(const BackendOptions& options, const estimator_bench::SimRunOptions& run_options) {
  static const sim::SimulatedSequence* sequence = [] {
    sim::Scenario scenario = sim::HuangCircleScenario(/*td_s=*/0.03, /*seed=*/6);
    scenario.trajectory.circle.duration_s = 8.0;
    scenario.trajectory.circle.laps = 0.4;
    scenario.features.max_per_frame = 150;
    StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario);
    CHECK(seq.ok()) << seq.status().message();
    return new sim::SimulatedSequence(std::move(seq).value());
  }();
  const std::vector<TrackedFrame> frames = estimator_bench::TrackedFrames(*sequence);
  EstimatorSensors sensors;
  sensors.cameras = {sequence->truth.cameras[0]};
  sensors.imu_noise = sequence->truth.imu.noise;
  StatusOr<SlidingWindowEstimator> estimator = SlidingWindowEstimator::Create(options, sensors);
  CHECK(estimator.ok()) << estimator.status().message();
  return estimator_bench::RunEstimator(&*estimator, *sequence, frames,
                                       estimator_bench::TruthHandoff(*sequence, frames, run_options));
}

TEST(EstimatorFixedCalibration, TimeOffsetStaysAtTheHandoffValue) {
  BackendOptions options = estimator_bench::DeterministicOptions();
  options.estimator.estimate_td = false;
  estimator_bench::SimRunOptions run_options;
  run_options.td_error_s = 0.01;
  const SimRun run = RunShortCircle(options, run_options);
  ASSERT_EQ(run.final_status, EstimatorStatus::kTracking) << run.last_error;
  ASSERT_GT(run.frames.size(), 100u);
  bool extrinsic_moved = false;
  for (const auto& f : run.frames) {
    ASSERT_EQ(f.output.td, run.td_handoff);
    extrinsic_moved |= (f.output.T_b_c.p() - run.T_b_c_handoff.p()).norm() > 1e-3;
  }
  EXPECT_TRUE(extrinsic_moved);
}

TEST(EstimatorFixedCalibration, ExtrinsicStaysAtTheHandoffValue) {
  BackendOptions options = estimator_bench::DeterministicOptions();
  options.estimator.estimate_extrinsic = false;
  estimator_bench::SimRunOptions run_options;
  run_options.extrinsic_rotation_error_deg = 0.0;
  run_options.extrinsic_translation_error_m = 0.0;
  const SimRun run = RunShortCircle(options, run_options);
  ASSERT_EQ(run.final_status, EstimatorStatus::kTracking) << run.last_error;
  ASSERT_GT(run.frames.size(), 100u);
  for (const auto& f : run.frames) {
    ASSERT_EQ(f.output.T_b_c.p(), run.T_b_c_handoff.p());
    ASSERT_EQ(f.output.T_b_c.q().coeffs(), run.T_b_c_handoff.q().coeffs());
  }
  // With the true extrinsic the time offset is still recovered from a 20 ms error.
  EXPECT_LT(std::abs(run.frames.back().output.td - run.td_true), 2e-3);
}

}  // namespace
}  // namespace vio
