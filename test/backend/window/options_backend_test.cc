// BackendOptions: validation messages and the YAML mapping of both sections (marginalization,
// estimator: enums as strings, save and reload, errors naming key and line).

#include "vio/io/options_backend.h"

#include <gtest/gtest.h>

namespace vio::io {
namespace {

StatusOr<BackendOptions> Parse(const std::string& text) {
  auto node = ParseYamlString(text, "<test>");
  if (!node.ok()) return node.status();
  BackendOptions options;
  const YamlReader root(*node, "<test>");
  if (Status s = ReadBackendOptions(root.Child("backend"), &options); !s.ok()) return s;
  return options;
}

TEST(OptionsBackend, ReadsFieldsAndSaveReloadIsIdentity) {
  const auto o = Parse("backend:\n  marginalization:\n    relative_eigenvalue_threshold: 1.0e-8\n");
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_DOUBLE_EQ(o->marginalization.relative_eigenvalue_threshold, 1e-8);

  BackendOptions a;
  a.marginalization.relative_eigenvalue_threshold = 3.25e-9;
  YAML::Node root;
  root["backend"] = BackendOptionsToYaml(a);
  const auto b = Parse(YAML::Dump(root));
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_DOUBLE_EQ(b->marginalization.relative_eigenvalue_threshold, 3.25e-9);
  EXPECT_EQ(YAML::Dump(BackendOptionsToYaml(a)), YAML::Dump(BackendOptionsToYaml(*b)));
}

TEST(OptionsBackend, ErrorsNameKeyAndLine) {
  const auto typo = Parse("backend:\n  marginalisation:\n    relative_eigenvalue_threshold: 1.0e-8\n");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status().message().find("marginalisation"), std::string::npos) << typo.status().message();

  const auto nested_typo = Parse("backend:\n  marginalization:\n    threshold: 1.0e-8\n");
  ASSERT_FALSE(nested_typo.ok());
  EXPECT_NE(nested_typo.status().message().find("threshold"), std::string::npos) << nested_typo.status().message();

  const auto wrong_type = Parse("backend:\n  marginalization:\n    relative_eigenvalue_threshold: tiny\n");
  ASSERT_FALSE(wrong_type.ok());
  EXPECT_NE(wrong_type.status().message().find("backend.marginalization.relative_eigenvalue_threshold"),
            std::string::npos)
      << wrong_type.status().message();
  EXPECT_NE(wrong_type.status().message().find(":3"), std::string::npos) << wrong_type.status().message();

  const auto invalid = Parse("backend:\n  marginalization:\n    relative_eigenvalue_threshold: 2.0\n");
  ASSERT_FALSE(invalid.ok());
  EXPECT_NE(invalid.status().message().find("relative_eigenvalue_threshold"), std::string::npos)
      << invalid.status().message();
}

TEST(EstimatorOptions, DefaultsAreValid) { EXPECT_TRUE(EstimatorOptions().Validate().ok()); }

TEST(EstimatorOptions, ValidateNamesTheField) {
  EstimatorOptions o;
  o.max_imu_gap_s = 0.0;
  EXPECT_NE(o.Validate().message().find("max_imu_gap_s"), std::string::npos) << o.Validate().message();
  o = EstimatorOptions();
  o.max_bridged_imu_gap_s = 0.5 * o.max_imu_gap_s;
  EXPECT_NE(o.Validate().message().find("max_bridged_imu_gap_s"), std::string::npos) << o.Validate().message();
  o.max_bridged_imu_gap_s = o.max_imu_gap_s;  // no bridging
  EXPECT_TRUE(o.Validate().ok()) << o.Validate().message();
  o.imu_gap_accel_noise_density = 0.0;
  EXPECT_NE(o.Validate().message().find("imu_gap_accel_noise_density"), std::string::npos);
  o = EstimatorOptions();
  o.min_observations = 1;
  EXPECT_NE(o.Validate().message().find("min_observations"), std::string::npos);
  o = EstimatorOptions();
  o.max_depth_m = o.min_depth_m;
  EXPECT_NE(o.Validate().message().find("max_depth_m"), std::string::npos);
  o = EstimatorOptions();
  o.max_solver_time_s = 0.0;  // no wall-clock cap
  EXPECT_TRUE(o.Validate().ok()) << o.Validate().message();
  o.max_solver_time_s = -0.1;
  EXPECT_NE(o.Validate().message().find("max_solver_time_s"), std::string::npos);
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
