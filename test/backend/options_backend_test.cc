// YAML mapping of BackendOptions and the shipped configs/euroc_mono.yaml.

#include "vio/io/options_backend.h"

#include <filesystem>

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


}  // namespace
}  // namespace vio::io
