// Feature-level simulation: clocks and time offsets, observations, IMU noise, scenario files.

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "vio/core/so3.h"
#include "vio/io/yaml_util.h"
#include "vio/sim/scenario_yaml.h"
#include "vio/sim/simulator.h"

namespace vio::sim {
namespace {

// From CMake, not __FILE__: a build through ccache with CCACHE_BASEDIR compiles with relative
// source paths, which do not resolve from the test's working directory.
std::string ConfigDir() { return std::string(VIO_CONFIGS_DIR) + "/sim"; }

/// Huang et al.'s setup, shortened to 4 s, plus an asynchronous second camera (EuRoC cam1 model).
Scenario TwoCameraScenario() {
  Scenario s = HuangCircleScenario(0.05, 11);
  s.trajectory.circle.duration_s = 4.0;
  s.trajectory.circle.laps = 0.2;
  SimCamera second = EurocCam1();
  second.calibration.td = -0.0123;
  second.calibration.rate_hz = 15.0;
  second.phase_s = 0.021;
  s.cameras.push_back(second);
  return s;
}

TEST(SimFeaturesTest, StampsPlusTdAreTheExposureTimes) {
  const Scenario scenario = TwoCameraScenario();
  const auto seq = SimulateFeatures(scenario);
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  std::map<int, int> count;
  for (size_t n = 0; n < seq->frames.size(); ++n) {
    const FeatureFrame& f = seq->frames[n];
    const SimCamera& camera = scenario.cameras[f.camera];
    EXPECT_EQ(f.t_exposure, seq->ToSeconds(f.t_ns) + camera.calibration.td);
    EXPECT_EQ(seq->truth.cameras[f.camera].td, camera.calibration.td);
    // Stamps on the camera's own grid phase + k / rate.
    const double k = (seq->ToSeconds(f.t_ns) - camera.phase_s) * camera.calibration.rate_hz;
    EXPECT_NEAR(k, std::round(k), 1e-6);
    EXPECT_EQ(f.index, count[f.camera]++);
    // Poses are the trajectory's at the exposure, through T_b_c.
    const Pose expected = seq->trajectory->T_w_b(f.t_exposure) * camera.calibration.T_b_c;
    EXPECT_LT((expected.p() - f.T_w_c.p()).norm(), 1e-12);
    if (n > 0) {
      EXPECT_LE(seq->frames[n - 1].t_ns, f.t_ns);
    }
    // The IMU brackets every exposure.
    EXPECT_GE(f.t_exposure, seq->ToSeconds(seq->imu.front().t_ns));
    EXPECT_LE(f.t_exposure, seq->ToSeconds(seq->imu.back().t_ns));
  }
  EXPECT_NEAR(count[0], 3.5 * 20, 2);  // 4 s minus the 0.25 s margins
  EXPECT_NEAR(count[1], 3.5 * 15, 2);
}

TEST(SimFeaturesTest, ObservationsAreProjectionsOfWallLandmarks) {
  const auto seq = SimulateFeatures(TwoCameraScenario());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  double sum_sq = 0.0;
  int n = 0;
  for (const FeatureFrame& f : seq->frames) {
    EXPECT_GT(f.obs.size(), 100u);
    EXPECT_LE(f.obs.size(), 500u);
    for (size_t i = 0; i < f.obs.size(); i += 17) {
      const FeatureObservation& o = f.obs[i];
      const Landmark& l = seq->landmarks.at(o.landmark_id);
      Eigen::Vector2d uv;
      ASSERT_TRUE(ProjectToFrame(*seq, f, l.p_w, &uv));
      EXPECT_LT((uv - o.uv_ideal).norm(), 1e-9);
      Eigen::Vector3d p_w;
      ASSERT_TRUE(BackProjectFromFrame(*seq, f, o.uv_ideal, &p_w));
      EXPECT_LT((p_w - l.p_w).norm(), 1e-6) << "the landmark lies on the wall the renderer draws";
    }
    for (const FeatureObservation& o : f.obs) {
      sum_sq += (o.uv_noisy - o.uv_ideal).squaredNorm();
      n += 2;
    }
  }
  EXPECT_NEAR(std::sqrt(sum_sq / n), 1.0, 0.03);  // FeatureOptions::pixel_noise_sigma
}

TEST(SimFeaturesTest, TracksPersistAcrossFrames) {
  const auto seq = SimulateFeatures(TwoCameraScenario());
  ASSERT_TRUE(seq.ok());
  const std::vector<const FeatureFrame*> frames = seq->CameraFrames(0);
  double kept = 0.0;
  for (size_t k = 1; k < frames.size(); ++k) {
    std::set<int64_t> previous;
    for (const FeatureObservation& o : frames[k - 1]->obs) previous.insert(o.landmark_id);
    int common = 0;
    for (const FeatureObservation& o : frames[k]->obs) common += previous.count(o.landmark_id);
    kept += static_cast<double>(common) / frames[k - 1]->obs.size();
  }
  EXPECT_GT(kept / (frames.size() - 1), 0.85);
}

TEST(SimFeaturesTest, ImuNoiseAndBiasFollowTheDensities) {
  Scenario scenario = HuangCircleScenario(0.0, 5);
  scenario.trajectory.circle.duration_s = 60.0;
  const auto seq = SimulateFeatures(scenario);
  ASSERT_TRUE(seq.ok());
  const double dt = 1.0 / scenario.imu.rate_hz;
  const ImuNoise& noise = scenario.imu.noise;
  double gyro_sq = 0.0, accel_sq = 0.0, bg_step_sq = 0.0, ba_step_sq = 0.0;
  const size_t n = seq->imu.size();
  ASSERT_EQ(seq->groundtruth.size(), n);
  EXPECT_LT((seq->groundtruth.front().bg - scenario.imu.bg0).norm(), 1e-15);
  for (size_t k = 0; k < n; ++k) {
    const ImuSample ideal = seq->trajectory->IdealImu(seq->ToSeconds(seq->imu[k].t_ns));
    gyro_sq += (seq->imu[k].gyro - ideal.gyro - seq->groundtruth[k].bg).squaredNorm();
    accel_sq += (seq->imu[k].accel - ideal.accel - seq->groundtruth[k].ba).squaredNorm();
    if (k > 0) {
      bg_step_sq += (seq->groundtruth[k].bg - seq->groundtruth[k - 1].bg).squaredNorm();
      ba_step_sq += (seq->groundtruth[k].ba - seq->groundtruth[k - 1].ba).squaredNorm();
    }
  }
  EXPECT_NEAR(std::sqrt(gyro_sq / (3 * n)), noise.GyroSampleSigma(dt), 0.02 * noise.GyroSampleSigma(dt));
  EXPECT_NEAR(std::sqrt(accel_sq / (3 * n)), noise.AccelSampleSigma(dt), 0.02 * noise.AccelSampleSigma(dt));
  EXPECT_NEAR(std::sqrt(bg_step_sq / (3 * (n - 1))), noise.GyroBiasStepSigma(dt), 0.02 * noise.GyroBiasStepSigma(dt));
  EXPECT_NEAR(std::sqrt(ba_step_sq / (3 * (n - 1))), noise.AccelBiasStepSigma(dt), 0.02 * noise.AccelBiasStepSigma(dt));
}

TEST(SimFeaturesTest, SameSeedSameSequence) {
  Scenario a = TwoCameraScenario();
  const auto first = SimulateFeatures(a).value();
  const auto again = SimulateFeatures(a).value();
  a.seed = 12;
  const auto other = SimulateFeatures(a).value();
  ASSERT_EQ(first.imu.size(), again.imu.size());
  EXPECT_EQ(first.imu[100].gyro, again.imu[100].gyro);
  EXPECT_NE(first.imu[100].gyro, other.imu[100].gyro);
  EXPECT_EQ(first.frames[3].obs[7].uv_noisy, again.frames[3].obs[7].uv_noisy);
}

TEST(SimFeaturesTest, GroundTruthAtCameraRate) {
  Scenario s = TwoCameraScenario();
  s.groundtruth_rate = GroundTruthRate::kCamera;
  const auto seq = SimulateFeatures(s).value();
  const std::vector<const FeatureFrame*> frames = seq.CameraFrames(0);
  ASSERT_EQ(seq.groundtruth.size(), frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(seq.groundtruth[k].t_ns, seq.ToNs(frames[k]->t_exposure));
    EXPECT_TRUE(seq.groundtruth[k].has_velocity_and_biases);
  }
}

TEST(SimFeaturesTest, InvalidScenariosAreRejected) {
  Scenario s = HuangCircleScenario(0.0, 1);
  s.cameras.clear();
  EXPECT_FALSE(SimulateFeatures(s).ok());
  s = HuangCircleScenario(0.5, 1);  // |td| beyond camera_margin_s
  EXPECT_FALSE(SimulateFeatures(s).ok());
  s = HuangCircleScenario(0.0, 1);
  s.cameras[0].phase_s = 0.2;  // beyond 1 / rate
  EXPECT_FALSE(s.Validate().ok());
  s = EurocRoomScenario("/nonexistent/groundtruth.txt", 0.0, 1);
  const auto missing = SimulateFeatures(s);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/groundtruth.txt"), std::string::npos);
}

TEST(SimFeaturesTest, PresetsLoadAndMatchTheCodeDefaults) {
  const auto huang = LoadScenario(ConfigDir() + "/huang_circle.yaml");
  ASSERT_TRUE(huang.ok()) << huang.status().message();
  const Scenario code = HuangCircleScenario(0.0, 1);
  EXPECT_EQ(huang->cameras.size(), 1u);
  EXPECT_EQ(huang->cameras[0].calibration.params, code.cameras[0].calibration.params);
  EXPECT_LT((huang->cameras[0].calibration.T_b_c.Matrix() - code.cameras[0].calibration.T_b_c.Matrix()).norm(), 1e-12);
  EXPECT_EQ(huang->imu.bg0, code.imu.bg0);
  EXPECT_EQ(huang->imu.ba0, code.imu.ba0);
  EXPECT_EQ(huang->imu.noise.gyro_random_walk, code.imu.noise.gyro_random_walk);
  EXPECT_EQ(huang->cameras[0].calibration.width, 640);

  const auto euroc = LoadScenario(ConfigDir() + "/euroc_room.yaml");
  ASSERT_TRUE(euroc.ok()) << euroc.status().message();
  EXPECT_EQ(euroc->trajectory.type, TrajectoryType::kGroundTruth);
  // Relative to the scenario file: configs/sim/../../../shared/data/...
  EXPECT_EQ(std::filesystem::path(euroc->trajectory.groundtruth_path).filename(), "V1_01_easy.txt");
  EXPECT_TRUE(std::filesystem::path(euroc->trajectory.groundtruth_path).is_absolute() ||
              euroc->trajectory.groundtruth_path.find("shared/data") != std::string::npos);
  const CameraCalibration cam0 = EurocCam0().calibration;
  EXPECT_EQ(euroc->cameras[0].calibration.params, cam0.params);
  EXPECT_LT((euroc->cameras[0].calibration.T_b_c.Matrix() - cam0.T_b_c.Matrix()).norm(), 1e-12);

  // The realistic preset: the same rig and motion, with image effects on.
  const auto realistic = LoadScenario(ConfigDir() + "/euroc_room_realistic.yaml");
  ASSERT_TRUE(realistic.ok()) << realistic.status().message();
  EXPECT_EQ(realistic->trajectory.groundtruth_path, euroc->trajectory.groundtruth_path);
  EXPECT_EQ(realistic->cameras[0].calibration.params, cam0.params);
  EXPECT_LT((realistic->cameras[0].calibration.T_b_c.Matrix() - cam0.T_b_c.Matrix()).norm(), 1e-12);
  EXPECT_EQ(realistic->imu.noise.accel_noise_density, euroc->imu.noise.accel_noise_density);
  EXPECT_GT(realistic->render.pixel_noise_sigma, 0.0);
  EXPECT_GT(realistic->render.blur_sigma_px, 0.0);
  EXPECT_GT(realistic->render.exposure_amplitude, 0.0);
}

TEST(SimFeaturesTest, ScenarioErrorsNameFileLineAndKey) {
  const std::string text = "seed: 3\ncameras:\n  - params: [1, 1, 0, 0, 0, 0, 0, 0]\n    rate_hz: 20\n    tdd_s: 0.1\n";
  const auto node = io::ParseYamlString(text, "bad.yaml");
  ASSERT_TRUE(node.ok());
  const auto parsed = ParseScenario(io::YamlReader(*node, "bad.yaml"), ".");
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(parsed.status().message().find("bad.yaml:5"), std::string::npos) << parsed.status().message();
  EXPECT_NE(parsed.status().message().find("tdd_s"), std::string::npos) << parsed.status().message();

  const auto node2 = io::ParseYamlString("trajectory:\n  type: spiral\ncameras: []\n", "t.yaml");
  const auto parsed2 = ParseScenario(io::YamlReader(*node2, "t.yaml"), ".");
  ASSERT_FALSE(parsed2.ok());
  EXPECT_NE(parsed2.status().message().find("t.yaml:2"), std::string::npos) << parsed2.status().message();
}

TEST(SimFeaturesTest, SceneEnclosesAnyTrajectoryWithMargins) {
  const std::unique_ptr<Trajectory> circle = MakeCircleTrajectory({}).value();
  for (const SceneKind kind : {SceneKind::kRoom, SceneKind::kHall}) {
    SceneOptions options;
    options.kind = kind;
    const Scene scene = Scene::FitToTrajectory(options, *circle, 1).value();
    const Eigen::AlignedBox3d bounds = PositionBounds(*circle);
    const double margin = kind == SceneKind::kRoom ? 2.0 : 8.0;
    EXPECT_LE(scene.box().min().x(), bounds.min().x() - margin + 1e-9);
    EXPECT_GE(scene.box().max().y(), bounds.max().y() + margin - 1e-9);
    EXPECT_NEAR(scene.box().min().z(), bounds.min().z() - options.floor_clearance_m, 1e-9);
    EXPECT_GE(scene.box().sizes().minCoeff(), kind == SceneKind::kRoom ? 4.0 : 10.0);
    // Texture scale follows the box: 1/16 of its shortest horizontal side.
    EXPECT_NEAR(scene.base_cell_m(), std::min(scene.box().sizes().x(), scene.box().sizes().y()) / 16.0, 1e-12);
  }
  // A long trajectory (40 m wide) gets a box around it rather than the 8 m minimum.
  RichRotationTrajectoryOptions wide;
  wide.amplitude_m = Eigen::Vector3d(20.0, 3.0, 0.5);
  const Scene scene = Scene::FitToTrajectory({}, *MakeRichRotationTrajectory(wide).value(), 1).value();
  EXPECT_GT(scene.box().sizes().x(), 43.9);
}

}  // namespace
}  // namespace vio::sim
