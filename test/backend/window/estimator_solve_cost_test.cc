// The per-frame cost levers of the estimator's solve (issue 15): the early stop after an accepted
// iteration and the landmark selection spread over the image.

#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "../../../backend/window/src/estimator_types.h"
#include "sim_run.h"

namespace vio {
namespace {

using estimator_internal::Landmark;
using estimator_internal::Observation;

// A landmark last seen at uv with a track of `length` observations.
Landmark At(double u, double v, int length) {
  Landmark l;
  Observation o;
  o.uv = Eigen::Vector2d(u, v);
  l.observations.assign(static_cast<size_t>(length), o);
  return l;
}

// Four landmarks with long tracks crowd the top-left quarter; one short one sits in each other
// quarter. Ranked by track length, the first four are all top-left; spread over a 2 x 2 grid, the
// first four cover the four quarters, and the rest keep the ranking.
TEST(SpreadOverImage, TakesTheBestOfEveryCellPerRound) {
  std::vector<Landmark> landmarks = {At(-0.9, -0.9, 9), At(-0.8, -0.9, 8), At(-0.9, -0.8, 7), At(-0.8, -0.8, 6),
                                     At(0.9, -0.9, 3),  At(-0.9, 0.9, 3),  At(0.9, 0.9, 3)};
  std::vector<Landmark*> ranked;
  for (Landmark& l : landmarks) ranked.push_back(&l);

  std::vector<Landmark*> unchanged = ranked;
  estimator_internal::SpreadOverImage(1, &unchanged);
  EXPECT_EQ(unchanged, ranked);

  std::vector<Landmark*> spread = ranked;
  estimator_internal::SpreadOverImage(2, &spread);
  ASSERT_EQ(spread.size(), ranked.size());
  const std::vector<Landmark*> expected = {ranked[0], ranked[4], ranked[5], ranked[6], ranked[1], ranked[2], ranked[3]};
  EXPECT_EQ(spread, expected);
  std::set<std::pair<bool, bool>> quarters;
  for (int i = 0; i < 4; ++i) {
    quarters.insert({spread[i]->observations.back().uv.x() > 0, spread[i]->observations.back().uv.y() > 0});
  }
  EXPECT_EQ(quarters.size(), 4u);
}

// The simulated circle of estimator_sim_test, from a hand-off with a wrong calibration.
estimator_bench::SimRun RunCircle(const BackendOptions& options) {
  static const sim::SimulatedSequence* sequence = [] {
    sim::Scenario scenario = sim::HuangCircleScenario(/*td_s=*/0.03, /*seed=*/3);
    scenario.trajectory.circle.duration_s = 10.0;
    scenario.trajectory.circle.laps = 0.5;
    scenario.features.max_per_frame = 150;
    StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario);
    CHECK(seq.ok()) << seq.status().message();
    return new sim::SimulatedSequence(std::move(seq).value());
  }();
  return estimator_bench::RunFromTruthHandoff(options, *sequence);
}

int TotalIterations(const estimator_bench::SimRun& run) {
  int total = 0;
  for (const auto& f : run.frames) total += f.output.solver_iterations;
  return total;
}

// The early stop saves iterations (the step Ceres would compute and discard) and the estimate stays
// as good: same bounds as estimator_sim_test's on the trajectory and the calibration.
TEST(EarlyStop, SavesIterationsAndKeepsTheEstimate) {
  BackendOptions full = estimator_bench::DeterministicOptions();
  BackendOptions early = full;
  early.estimator.early_stop_relative_decrease = 0.01;
  const estimator_bench::SimRun a = RunCircle(full);
  const estimator_bench::SimRun b = RunCircle(early);
  ASSERT_EQ(a.final_status, EstimatorStatus::kTracking) << a.last_error;
  ASSERT_EQ(b.final_status, EstimatorStatus::kTracking) << b.last_error;
  ASSERT_EQ(a.frames.size(), b.frames.size());
  const int iterations_full = TotalIterations(a);
  const int iterations_early = TotalIterations(b);
  std::printf("iterations %d -> %d, ATE %.4f -> %.4f m\n", iterations_full, iterations_early,
              estimator_bench::AlignedAte(a.frames), estimator_bench::AlignedAte(b.frames));
  EXPECT_LT(iterations_early, iterations_full);
  const EstimatorFrameOutput& last = b.frames.back().output;
  EXPECT_LT(estimator_bench::AlignedAte(b.frames), 0.04);
  EXPECT_LT(std::abs(last.td - b.td_true) * 1e3, 1.5);
  EXPECT_LT(estimator_bench::RotationErrorDeg(last.T_b_c, b.T_b_c_true), 0.3);
  EXPECT_LT((last.T_b_c.p() - b.T_b_c_true.p()).norm(), 0.025);
}

}  // namespace
}  // namespace vio
