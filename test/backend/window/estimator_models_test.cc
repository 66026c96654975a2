// The feature-velocity reprojection model (Qin & Shen) end to end, on near-noise-free features.
//
// Measured (seed 6, 8 s circle, 0.01 px): td error 20 ms at hand-off -> 0.71 ms, ATE 0.015 m. With
// 1 px noise the same run ends 55 ms off (ATE 0.16 m): shifting an observation along its
// backward-difference velocity interpolates between two noisy observations, which lowers the
// cost and biases td; imu_interpolation (the default) has no such term.

#include <cmath>

#include <gtest/gtest.h>

#include "sim_run.h"

namespace vio {
namespace {

TEST(EstimatorModels, FeatureVelocityModelReducesTheTimeOffsetError) {
  sim::Scenario scenario = sim::HuangCircleScenario(/*td_s=*/0.03, /*seed=*/6);
  scenario.trajectory.circle.duration_s = 8.0;
  scenario.trajectory.circle.laps = 0.4;
  scenario.features.max_per_frame = 150;
  scenario.features.pixel_noise_sigma = 0.01;
  const sim::SimulatedSequence sequence = sim::SimulateFeatures(scenario).value();
  const std::vector<TrackedFrame> frames = estimator_bench::TrackedFrames(sequence);
  BackendOptions options = estimator_bench::DeterministicOptions();
  options.estimator.reprojection_model = ReprojectionModel::kFeatureVelocity;
  EstimatorSensors sensors;
  sensors.cameras = {sequence.truth.cameras[0]};
  sensors.imu_noise = sequence.truth.imu.noise;
  SlidingWindowEstimator estimator = SlidingWindowEstimator::Create(options, sensors).value();
  const estimator_bench::SimRun run =
      estimator_bench::RunEstimator(&estimator, sequence, frames, estimator_bench::TruthHandoff(sequence, frames, {}));
  ASSERT_EQ(run.final_status, EstimatorStatus::kTracking) << run.last_error;
  ASSERT_GT(run.frames.size(), 100u);
  const double td_err = std::abs(run.frames.back().output.camera0().td - run.td_true);
  std::printf("feature velocity: td err %.2f ms ATE %.4f m\n", td_err * 1e3, estimator_bench::AlignedAte(run.frames));
  EXPECT_LT(td_err, 0.005);
  EXPECT_LT(estimator_bench::AlignedAte(run.frames), 0.06);
}

}  // namespace
}  // namespace vio
