#pragma once
// The feature-level sequence of the window estimator's simulation tests: Huang et al.'s circle, one
// lap in 20 s, at most 150 features per frame, images taken 30 ms after their stamps; simulated once
// per seed and test program.

#include <map>
#include <memory>
#include <vector>

#include "sim_run.h"

namespace vio::estimator_test {

constexpr double kCircleTrueTd = 0.03;  // s

struct CircleData {
  sim::SimulatedSequence sequence;
  std::vector<TrackedFrame> frames;
};

inline const CircleData& SimulatedCircle(uint64_t seed) {
  static std::map<uint64_t, std::unique_ptr<const CircleData>> cache;
  std::unique_ptr<const CircleData>& data = cache[seed];
  if (!data) {
    sim::Scenario scenario = sim::HuangCircleScenario(kCircleTrueTd, seed);
    scenario.trajectory.circle.duration_s = 20.0;
    scenario.trajectory.circle.laps = 1.0;
    scenario.features.max_per_frame = 150;
    StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario);
    CHECK(seq.ok()) << seq.status().message();
    auto d = std::make_unique<CircleData>(CircleData{std::move(seq).value(), {}});
    d->frames = estimator_bench::TrackedFrames(d->sequence);
    data = std::move(d);
  }
  return *data;
}

}  // namespace vio::estimator_test
