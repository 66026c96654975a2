// The shipped configuration file and the pipeline-level loader.

#include <fstream>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vio/io/options_pipeline.h"

namespace vio::io {
namespace {

const std::string kShippedConfig = std::string(VIO_CONFIGS_DIR) + "/euroc_mono.yaml";

std::string WriteConfig(const std::string& name, const std::string& text) {
  std::string path = test::MakeTempDir(name) + "/config.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(OptionsPipeline, ShippedConfigHoldsExactlyTheCodeDefaults) {
  const StatusOr<PipelineOptions> shipped = LoadPipelineOptions(kShippedConfig);
  ASSERT_TRUE(shipped.ok()) << shipped.status().message();
  EXPECT_EQ(YAML::Dump(PipelineOptionsToYaml(*shipped)), YAML::Dump(PipelineOptionsToYaml(PipelineOptions())));
}

TEST(OptionsPipeline, ShippedConfigSetsEveryFieldExplicitly) {
  // Every parameter has its documented default in configs/: the file names every key the code has.
  const YAML::Node shipped = LoadYamlFile(kShippedConfig).value();
  const YAML::Node all = PipelineOptionsToYaml(PipelineOptions());
  for (const char* section : {"frontend", "initializer", "backend", "msckf", "imu"}) {
    ASSERT_TRUE(shipped[section]) << section;
    for (const auto& key : all[section]) {
      const std::string name = key.first.as<std::string>();
      EXPECT_TRUE(shipped[section][name]) << section << "." << name << " is missing from " << kShippedConfig;
    }
  }
}

TEST(OptionsPipeline, ShippedConfigSetsTheEstimatorChoice) {
  const YAML::Node shipped = LoadYamlFile(kShippedConfig).value();
  ASSERT_TRUE(shipped["estimator"]) << "estimator: is missing from " << kShippedConfig;
  EXPECT_EQ(shipped["estimator"].as<std::string>(), "window");
}

TEST(OptionsPipeline, EstimatorKeyChoosesTheBackend) {
  EXPECT_EQ(LoadPipelineOptions("").value().estimator, EstimatorKind::kWindow);
  const std::string path = WriteConfig("pipeline_estimator", "estimator: msckf\nbackend:\n  estimator: {}\n");
  const StatusOr<PipelineOptions> options = LoadPipelineOptions(path);
  ASSERT_TRUE(options.ok()) << options.status().message();
  EXPECT_EQ(options->estimator, EstimatorKind::kMsckf);
  EXPECT_EQ(YAML::Dump(PipelineOptionsToYaml(*options)["estimator"]), "msckf");
}

TEST(OptionsPipeline, UnknownEstimatorNamesFileLineAndChoices) {
  const std::string path = WriteConfig("pipeline_bad_estimator", "frontend: {}\nestimator: kalman\n");
  const StatusOr<PipelineOptions> options = LoadPipelineOptions(path);
  ASSERT_FALSE(options.ok());
  const std::string& message = options.status().message();
  EXPECT_NE(message.find(path + ":2"), std::string::npos) << message;
  EXPECT_NE(message.find("estimator"), std::string::npos) << message;
  EXPECT_NE(message.find("window | msckf"), std::string::npos) << message;
}

TEST(OptionsPipeline, EmptyPathGivesDefaults) {
  const StatusOr<PipelineOptions> options = LoadPipelineOptions("");
  ASSERT_TRUE(options.ok());
  EXPECT_EQ(YAML::Dump(PipelineOptionsToYaml(*options)), YAML::Dump(PipelineOptionsToYaml(PipelineOptions())));
}

TEST(OptionsPipeline, UnknownSectionNamesFileLineAndKey) {
  const std::string path = WriteConfig("pipeline_unknown", "frontend:\n  max_features: 120\nfrontent:\n  x: 1\n");
  const StatusOr<PipelineOptions> options = LoadPipelineOptions(path);
  ASSERT_FALSE(options.ok());
  EXPECT_NE(options.status().message().find(path), std::string::npos) << options.status().message();
  EXPECT_NE(options.status().message().find("frontent"), std::string::npos) << options.status().message();
}

TEST(OptionsPipeline, SectionErrorsKeepTheirKeyPath) {
  const std::string path = WriteConfig("pipeline_bad_value", "initializer: {}\nfrontend:\n  max_features: many\n");
  const StatusOr<PipelineOptions> options = LoadPipelineOptions(path);
  ASSERT_FALSE(options.ok());
  EXPECT_NE(options.status().message().find("frontend.max_features"), std::string::npos) << options.status().message();
  EXPECT_NE(options.status().message().find(":3"), std::string::npos) << options.status().message();
}

TEST(OptionsPipeline, UnreadableFileIsAnError) {
  const StatusOr<PipelineOptions> options = LoadPipelineOptions("/nonexistent/config.yaml");
  ASSERT_FALSE(options.ok());
  EXPECT_NE(options.status().message().find("/nonexistent/config.yaml"), std::string::npos);
}

TEST(OptionsPipeline, ValuesOverrideDefaults) {
  const std::string path = WriteConfig("pipeline_override", "frontend:\n  max_features: 120\n");
  const StatusOr<PipelineOptions> options = LoadPipelineOptions(path);
  ASSERT_TRUE(options.ok()) << options.status().message();
  EXPECT_EQ(options->frontend.max_features, 120);
}

TEST(OptionsPipeline, MsckfZeroVelocityKeysAreReadAndValidated) {
  const std::string path = WriteConfig(
      "pipeline_msckf_zupt", "msckf:\n  zupt_enabled: false\n  zupt_max_disparity_px: 0.8\n  zupt_min_features: 20\n");
  const StatusOr<PipelineOptions> options = LoadPipelineOptions(path);
  ASSERT_TRUE(options.ok()) << options.status().message();
  EXPECT_FALSE(options->msckf.zupt_enabled);
  EXPECT_EQ(options->msckf.zupt_max_disparity_px, 0.8);
  EXPECT_EQ(options->msckf.zupt_min_features, 20);
  EXPECT_EQ(options->msckf.zupt_chi2_probability, MsckfOptions().zupt_chi2_probability);
  MsckfOptions bad = options->msckf;
  bad.zupt_max_disparity_px = -0.8;
  ASSERT_FALSE(bad.Validate().ok());
  EXPECT_NE(bad.Validate().message().find("msckf.zupt_max_disparity_px"), std::string::npos);
}

TEST(OptionsPipeline, ImuNoiseScaleMultipliesTheSensorDensities) {
  const std::string path =
      WriteConfig("pipeline_imu", "imu:\n  gyro_noise_density_scale: 8\n  accel_noise_density_scale: 10\n");
  const StatusOr<PipelineOptions> options = LoadPipelineOptions(path);
  ASSERT_TRUE(options.ok()) << options.status().message();
  const ImuNoise datasheet;
  const ImuNoise assumed = options->imu_noise_scale.Apply(datasheet);
  EXPECT_DOUBLE_EQ(assumed.gyro_noise_density, 8.0 * datasheet.gyro_noise_density);
  EXPECT_DOUBLE_EQ(assumed.accel_noise_density, 10.0 * datasheet.accel_noise_density);
  EXPECT_DOUBLE_EQ(assumed.gyro_random_walk, datasheet.gyro_random_walk);
  EXPECT_DOUBLE_EQ(assumed.accel_random_walk, datasheet.accel_random_walk);

  const std::string bad = WriteConfig("pipeline_imu_bad", "imu:\n  accel_random_walk_scale: 0\n");
  const StatusOr<PipelineOptions> rejected = LoadPipelineOptions(bad);
  ASSERT_FALSE(rejected.ok());
  EXPECT_NE(rejected.status().message().find("accel_random_walk_scale"), std::string::npos)
      << rejected.status().message();
  const std::string unknown = WriteConfig("pipeline_imu_unknown", "imu:\n  accel_noise_scale: 2\n");
  EXPECT_FALSE(LoadPipelineOptions(unknown).ok());
}

TEST(OptionsPipeline, RealImuPresetChangesOnlyImuNoiseKeyframesInertialGatesAndWindowSize) {
  const StatusOr<PipelineOptions> preset =
      LoadPipelineOptions(std::string(VIO_CONFIGS_DIR) + "/euroc_mono_real_imu.yaml");
  ASSERT_TRUE(preset.ok()) << preset.status().message();
  EXPECT_GT(preset->imu_noise_scale.accel_noise_density, 1.0);
  EXPECT_GT(preset->imu_noise_scale.gyro_noise_density, 1.0);
  EXPECT_GT(preset->imu_noise_scale.accel_random_walk, 1.0);
  EXPECT_GT(preset->imu_noise_scale.gyro_random_walk, 1.0);
  EXPECT_GT(preset->initializer.inertial.max_translation_sigma_m,
            PipelineOptions().initializer.inertial.max_translation_sigma_m);
  PipelineOptions same = *preset;
  EXPECT_LT(preset->initializer.keyframes.min_parallax_px, PipelineOptions().initializer.keyframes.min_parallax_px);
  same.imu_noise_scale = PipelineOptions().imu_noise_scale;
  same.initializer.keyframes = PipelineOptions().initializer.keyframes;
  same.initializer.inertial = PipelineOptions().initializer.inertial;
  EXPECT_GT(preset->backend.estimator.window_size, PipelineOptions().backend.estimator.window_size);
  same.backend.estimator.window_size = PipelineOptions().backend.estimator.window_size;
  EXPECT_EQ(YAML::Dump(PipelineOptionsToYaml(same)), YAML::Dump(PipelineOptionsToYaml(PipelineOptions())));
}

}  // namespace
}  // namespace vio::io
