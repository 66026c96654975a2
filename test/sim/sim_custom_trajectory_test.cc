// SimulateFeatures with a caller-supplied trajectory (used for motions the scenario kinds lack).

#include <memory>
#include <utility>

#include <gtest/gtest.h>

#include "vio/sim/simulator.h"
#include "vio/sim/trajectory.h"

namespace vio::sim {
namespace {

Scenario ShortHuangScenario() {
  Scenario s = HuangCircleScenario(0.05, 11);
  s.trajectory.circle.duration_s = 3.0;
  s.trajectory.circle.laps = 0.2;
  return s;
}

TEST(SimCustomTrajectoryTest, SameTrajectoryGivesTheSameSequence) {
  const Scenario scenario = ShortHuangScenario();
  const SimulatedSequence from_scenario = SimulateFeatures(scenario).value();
  StatusOr<std::unique_ptr<Trajectory>> circle = MakeCircleTrajectory(scenario.trajectory.circle);
  ASSERT_TRUE(circle.ok());
  // The scenario's own kind is ignored: a different one must not matter.
  Scenario other_kind = scenario;
  other_kind.trajectory.type = TrajectoryType::kGroundTruth;
  const StatusOr<SimulatedSequence> custom =
      SimulateFeatures(other_kind, std::shared_ptr<const Trajectory>(std::move(circle).value()));
  ASSERT_TRUE(custom.ok()) << custom.status().message();
  EXPECT_EQ(custom->time_origin_ns, scenario.time_origin_ns);
  ASSERT_EQ(custom->imu.size(), from_scenario.imu.size());
  for (size_t k = 0; k < custom->imu.size(); k += 97) {
    EXPECT_EQ(custom->imu[k].t_ns, from_scenario.imu[k].t_ns);
    EXPECT_EQ(custom->imu[k].gyro, from_scenario.imu[k].gyro);
    EXPECT_EQ(custom->imu[k].accel, from_scenario.imu[k].accel);
  }
  ASSERT_EQ(custom->frames.size(), from_scenario.frames.size());
  for (size_t k = 0; k < custom->frames.size(); ++k) {
    ASSERT_EQ(custom->frames[k].obs.size(), from_scenario.frames[k].obs.size()) << "frame " << k;
    EXPECT_EQ(custom->frames[k].t_ns, from_scenario.frames[k].t_ns);
    if (!custom->frames[k].obs.empty()) {
      EXPECT_EQ(custom->frames[k].obs[0].uv_noisy, from_scenario.frames[k].obs[0].uv_noisy);
    }
  }
}

TEST(SimCustomTrajectoryTest, NullTrajectoryAndBadScenarioAreRejected) {
  const Scenario scenario = ShortHuangScenario();
  const StatusOr<SimulatedSequence> null_trajectory = SimulateFeatures(scenario, nullptr);
  ASSERT_FALSE(null_trajectory.ok());
  EXPECT_NE(null_trajectory.status().message().find("trajectory"), std::string::npos);

  Scenario no_camera = scenario;
  no_camera.cameras.clear();
  StatusOr<std::unique_ptr<Trajectory>> circle = MakeCircleTrajectory(scenario.trajectory.circle);
  ASSERT_TRUE(circle.ok());
  const StatusOr<SimulatedSequence> bad =
      SimulateFeatures(no_camera, std::shared_ptr<const Trajectory>(std::move(circle).value()));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("cameras"), std::string::npos);
}

}  // namespace
}  // namespace vio::sim
