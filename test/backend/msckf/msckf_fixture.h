#pragma once
// Feature-level simulated data for the MSCKF tests: a sequence, its camera-0 tracked frames (noisy
// pixels), the truth hand-off (tools/estimator_bench/sim_run.h) and the IMU buffer.

#include <memory>
#include <utility>
#include <vector>

#include "sim_run.h"

namespace vio::msckf_test {

struct Fixture {
  sim::SimulatedSequence sequence;
  std::vector<TrackedFrame> frames;
  InitEstimate handoff;
  ImuBuffer imu;
};

/// Huang's circle, td 20 ms, seed 5, 80 features per frame, 8 s (0.4 laps) unless changed.
inline sim::Scenario ShortCircleScenario() {
  sim::Scenario scenario = sim::HuangCircleScenario(/*td_s=*/0.02, /*seed=*/5);
  scenario.trajectory.circle.duration_s = 8.0;
  scenario.trajectory.circle.laps = 0.4;
  scenario.features.max_per_frame = 80;
  return scenario;
}

/// The scenario simulated along `trajectory` (null: the scenario's own).
inline Fixture MakeFixture(const sim::Scenario& scenario, std::shared_ptr<const sim::Trajectory> trajectory = nullptr) {
  StatusOr<sim::SimulatedSequence> seq =
      trajectory ? sim::SimulateFeatures(scenario, std::move(trajectory)) : sim::SimulateFeatures(scenario);
  CHECK(seq.ok()) << seq.status().message();
  Fixture f{std::move(seq).value(), {}, {}, {}};
  f.frames = sim::ToTrackedFrames(f.sequence, 0, sim::PixelSource::kNoisy);
  f.handoff = estimator_bench::TruthHandoff(f.sequence, f.frames, estimator_bench::SimRunOptions());
  for (const ImuSample& s : f.sequence.ImuSamples()) CHECK(f.imu.Add(s).ok());
  return f;
}

}  // namespace vio::msckf_test
