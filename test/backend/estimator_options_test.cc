// EstimatorOptions: validation messages and the YAML mapping (enums as strings, save and reload).

#include <gtest/gtest.h>

#include "vio/io/options_backend.h"

namespace vio::io {
namespace {

StatusOr<BackendOptions> Parse(const std::string& text) {
  auto node = ParseYamlString(text, "<test>");
  if (!node.ok()) return node.status();
  BackendOptions options;
  if (Status s = ReadBackendOptions(YamlReader(*node, "<test>").Child("backend"), &options); !s.ok()) return s;
  return options;
}

TEST(EstimatorOptions, DefaultsAreValid) { EXPECT_TRUE(EstimatorOptions().Validate().ok()); }

TEST(EstimatorOptions, ValidateNamesTheField) {
  EstimatorOptions o;
  o.max_imu_gap_s = 0.0;
  EXPECT_NE(o.Validate().message().find("max_imu_gap_s"), std::string::npos) << o.Validate().message();
  o = EstimatorOptions();
  o.min_observations = 1;
  EXPECT_NE(o.Validate().message().find("min_observations"), std::string::npos);
  o = EstimatorOptions();
  o.max_depth_m = o.min_depth_m;
  EXPECT_NE(o.Validate().message().find("max_depth_m"), std::string::npos);
  BackendOptions b;
  b.estimator.num_threads = 0;
  EXPECT_NE(b.Validate().message().find("num_threads"), std::string::npos);
}

TEST(EstimatorOptions, YamlReadsEnumsAndSaveReloadIsIdentity) {
  const auto o = Parse(
      "backend:\n  estimator:\n    reprojection_model: feature_velocity\n    robust_loss: cauchy\n"
      "    window_size: 7\n    estimate_td: false\n");
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->estimator.reprojection_model, ReprojectionModel::kFeatureVelocity);
  EXPECT_EQ(o->estimator.robust_loss, RobustLoss::kCauchy);
  EXPECT_EQ(o->estimator.window_size, 7);
  EXPECT_FALSE(o->estimator.estimate_td);

  BackendOptions a;
  a.estimator.max_solver_time_s = 0.0125;
  a.estimator.keyframe_parallax_px = 17.5;
  a.estimator.reprojection_model = ReprojectionModel::kFeatureVelocity;
  YAML::Node root;
  root["backend"] = BackendOptionsToYaml(a);
  const auto b = Parse(YAML::Dump(root));
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(YAML::Dump(BackendOptionsToYaml(a)), YAML::Dump(BackendOptionsToYaml(*b)));
}

TEST(EstimatorOptions, YamlErrorsNameKeyAndLine) {
  const auto bad_enum = Parse("backend:\n  estimator:\n    reprojection_model: optical_flow\n");
  ASSERT_FALSE(bad_enum.ok());
  EXPECT_NE(bad_enum.status().message().find("backend.estimator.reprojection_model"), std::string::npos)
      << bad_enum.status().message();
  EXPECT_NE(bad_enum.status().message().find(":3"), std::string::npos) << bad_enum.status().message();

  const auto typo = Parse("backend:\n  estimator:\n    window_sise: 10\n");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status().message().find("window_sise"), std::string::npos) << typo.status().message();

  const auto invalid = Parse("backend:\n  estimator:\n    outlier_threshold_px: -1.0\n");
  ASSERT_FALSE(invalid.ok());
  EXPECT_NE(invalid.status().message().find("outlier_threshold_px"), std::string::npos) << invalid.status().message();
}

}  // namespace
}  // namespace vio::io
