// The IMU error model (ImuSimOptions::vibration, bias_instability) and its preset
// configs/sim/euroc_room_real_imu_model.yaml: a sequence simulated with the preset along V1_01's
// groundtruth must have the residual statistics of the real V1_01 IMU (the hybrid of its real IMU
// and the same groundtruth) within 30 %, on the statistics the 20 Hz groundtruth's spline cannot
// distort: per axis std from 5 Hz up, band std per band from 5 Hz up, open-loop integration error
// over 0.1 and 1 s. The datasheet model alone must fail the same check, or the check says nothing.

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vio/io/yaml_util.h"
#include "vio/sim/imu_residuals.h"
#include "vio/sim/recorded_imu.h"
#include "vio/sim/scenario_yaml.h"
#include "vio/sim/simulator.h"

namespace vio::sim {
namespace {

constexpr double kTolerance = 0.3;

std::string V101Dir() { return test::SharedDataDir() + "/euroc_micro/mav0"; }
std::string V101Groundtruth() { return V101Dir() + "/state_groundtruth_estimate0/data.csv"; }

/// The statistics compared, by name.
struct Stat {
  std::string name;
  double value = 0.0;
};

std::vector<Stat> Compared(const ImuResidualStats& s, const ImuResidualOptions& o) {
  std::vector<Stat> out;
  const std::pair<const char*, const SensorResidualStats*> sensors[] = {{"gyro", &s.gyro}, {"accel", &s.accel}};
  for (const auto& [name, sensor] : sensors) {
    const Eigen::Vector3d std_axes = SensorBandStd(*sensor, o);
    for (int a = 0; a < 3; ++a) {
      out.push_back({std::string(name) + " std from 5 Hz, axis " + "xyz"[a], std_axes[a]});
    }
    for (size_t b = 0; b < sensor->band_variance.size(); ++b) {
      if (o.band_edges_hz[b] < o.sensor_band_from_hz) continue;
      out.push_back({std::string(name) + " band std " + std::to_string(static_cast<int>(o.band_edges_hz[b])) + "-" +
                         std::to_string(static_cast<int>(o.band_edges_hz[b + 1])) + " Hz",
                     std::sqrt(sensor->band_variance[b].sum())});
    }
    for (size_t w = 0; w < sensor->integrated_rms.size(); ++w) {
      out.push_back({std::string(name) + " open-loop " + std::to_string(o.integration_windows_s[w]).substr(0, 3) + " s",
                     sensor->integrated_rms[w]});
    }
  }
  return out;
}

ImuResidualStats Measure(const StatusOr<SimulatedSequence>& sequence) {
  EXPECT_TRUE(sequence.ok()) << sequence.status().message();
  const StatusOr<ImuResidualStats> stats = MeasureImuResiduals(*sequence, ImuResidualOptions());
  EXPECT_TRUE(stats.ok()) << stats.status().message();
  return *stats;
}

/// The preset along V1_01's groundtruth (the real hybrid's motion, its knot spacing).
Scenario PresetAlongV101() {
  StatusOr<Scenario> s = LoadScenario(std::string(VIO_CONFIGS_DIR) + "/sim/euroc_room_real_imu_model.yaml");
  EXPECT_TRUE(s.ok()) << s.status().message();
  s->trajectory.groundtruth_path = V101Groundtruth();
  s->trajectory.spline.knot_spacing_s = 0.05;
  s->features.landmarks_per_m2 = 5.0;  // only the IMU is measured here
  return *s;
}

int CountWithin(const std::vector<Stat>& real, const std::vector<Stat>& sim) {
  int within = 0;
  for (size_t i = 0; i < real.size(); ++i) within += std::abs(sim[i].value / real[i].value - 1.0) <= kTolerance;
  return within;
}

TEST(SimImuErrorModelTest, PresetMatchesTheRealV101ResidualsWithin30Percent) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  const ImuResidualOptions options;
  HybridImuOptions hybrid;
  hybrid.imu_path = V101Dir() + "/imu0/data.csv";
  hybrid.fuse_imu = false;  // the residuals are against the groundtruth, which the fused motion follows
  Scenario real_scenario = EurocRoomScenario(V101Groundtruth(), 0.0, 1);
  real_scenario.features.landmarks_per_m2 = 5.0;
  const std::vector<Stat> real = Compared(Measure(SimulateHybrid(real_scenario, hybrid, nullptr)), options);
  const Scenario preset = PresetAlongV101();
  const std::vector<Stat> model = Compared(Measure(SimulateFeatures(preset)), options);
  Scenario datasheet_scenario = preset;
  datasheet_scenario.imu.vibration.clear();
  datasheet_scenario.imu.bias_instability = BiasInstability();
  const std::vector<Stat> datasheet = Compared(Measure(SimulateFeatures(datasheet_scenario)), options);

  ASSERT_EQ(real.size(), 16u);
  std::printf("| statistic | real V1_01 | model (preset) | model / real | datasheet only |\n|---|---|---|---|---|\n");
  for (size_t i = 0; i < real.size(); ++i) {
    std::printf("| %s | %.5f | %.5f | %.2f | %.5f |\n", real[i].name.c_str(), real[i].value, model[i].value,
                model[i].value / real[i].value, datasheet[i].value);
    EXPECT_NEAR(model[i].value / real[i].value, 1.0, kTolerance) << real[i].name;
  }
  // The datasheet model is far from the real IMU on every statistic: the check can fail.
  EXPECT_EQ(CountWithin(real, datasheet), 0);
}

TEST(SimImuErrorModelTest, DefaultsOffAndBadKeysAreClearErrors) {
  // Off by default: zero error, so presets without the keys simulate what they did before.
  const ImuSimOptions defaults;
  EXPECT_TRUE(defaults.vibration.empty());
  EXPECT_TRUE(defaults.bias_instability.gyro_std.isZero() && defaults.bias_instability.accel_std.isZero());

  auto parse_imu = [](const std::string& imu_yaml) {
    const std::string text = "trajectory: {type: huang_circle}\nimu:\n" + imu_yaml +
                             "cameras:\n  - {resolution: [640, 640], params: [460, 460, 255, 255, 0, 0, 0, 0]}\n";
    return ParseScenario(io::YamlReader(YAML::Load(text), "test.yaml"), ".");
  };
  const StatusOr<Scenario> ok = parse_imu(
      "  vibration:\n    - {frequency_hz: 90, bandwidth_hz: 20, accel_std: [1, 0.5, 0.8]}\n"
      "  bias_instability: {correlation_time_s: 2, gyro_std: [0.001, 0.001, 0.001]}\n");
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  ASSERT_EQ(ok->imu.vibration.size(), 1u);
  EXPECT_EQ(ok->imu.vibration[0].accel_std.y(), 0.5);
  EXPECT_EQ(ok->imu.bias_instability.correlation_time_s, 2.0);

  const std::vector<std::pair<std::string, std::string>> bad = {
      {"  vibration:\n    - {frequency_hz: 90, bandwidth_hz: 20, acel_std: [1, 1, 1]}\n", "acel_std"},
      {"  vibration:\n    - {frequency_hz: 120, bandwidth_hz: 20}\n", "frequency_hz"},
      {"  vibration:\n    - {bandwidth_hz: 20}\n", "frequency_hz"},
      {"  vibration: {frequency_hz: 90}\n", "vibration"},
      {"  bias_instability: {correlation_time_s: 0}\n", "correlation_time_s"},
      {"  bias_instability: {accel_std: [0.1, -0.1, 0.1]}\n", "accel_std"},
      {"  bias_instability: {tau: 1}\n", "tau"},
  };
  for (const auto& [yaml, key] : bad) {
    const StatusOr<Scenario> s = parse_imu(yaml);
    ASSERT_FALSE(s.ok()) << yaml;
    EXPECT_NE(s.status().message().find(key), std::string::npos) << s.status().message();
    EXPECT_NE(s.status().message().find("test.yaml"), std::string::npos) << s.status().message();
  }
}

}  // namespace
}  // namespace vio::sim
