// YAML mapping of FrontendOptions and the shipped configs/euroc_mono.yaml.

#include "vio/io/options_frontend.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace vio::io {
namespace {

StatusOr<FrontendOptions> Parse(const std::string& text) {
  auto node = ParseYamlString(text, "<test>");
  if (!node.ok()) return node.status();
  FrontendOptions options;
  const YamlReader root(*node, "<test>");
  if (Status s = ReadFrontendOptions(root.Child("frontend"), &options); !s.ok()) return s;
  return options;
}

TEST(OptionsFrontend, ReadsFieldsAndKeepsDefaults) {
  const auto o = Parse("frontend:\n  max_features: 200\n  clahe_enabled: true\n  ransac_threshold_px: 0.75\n");
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->max_features, 200);
  EXPECT_TRUE(o->clahe_enabled);
  EXPECT_DOUBLE_EQ(o->ransac_threshold_px, 0.75);
  EXPECT_EQ(o->window_size_px, FrontendOptions().window_size_px);
}

TEST(OptionsFrontend, SaveAndReloadIsIdentity) {
  FrontendOptions a;
  a.max_features = 97;
  a.min_distance_px = 12.5;
  a.grid_cols = 3;
  a.quality_level = 0.0123456789;
  a.subpixel_refinement = false;
  a.pyramid_levels = 2;
  a.window_size_px = 15;
  a.fb_threshold_px = 0.3;
  a.ransac_enabled = false;
  a.clahe_enabled = true;
  a.clahe_tiles = 4;
  a.max_frame_gap_s = 0.25;
  YAML::Node root;
  root["frontend"] = FrontendOptionsToYaml(a);
  const auto b = Parse(YAML::Dump(root));
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(YAML::Dump(FrontendOptionsToYaml(a)), YAML::Dump(FrontendOptionsToYaml(*b)));
  EXPECT_DOUBLE_EQ(b->quality_level, a.quality_level);
  EXPECT_EQ(b->max_features, 97);
  EXPECT_FALSE(b->ransac_enabled);
}

TEST(OptionsFrontend, ErrorsNameKeyAndLine) {
  const auto typo = Parse("frontend:\n  max_feature: 200\n");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status().message().find("max_feature"), std::string::npos) << typo.status().message();

  const auto wrong_type = Parse("frontend:\n  window_size_px: 21\n  max_features: lots\n");
  ASSERT_FALSE(wrong_type.ok());
  EXPECT_NE(wrong_type.status().message().find("frontend.max_features"), std::string::npos)
      << wrong_type.status().message();
  EXPECT_NE(wrong_type.status().message().find(":3"), std::string::npos) << wrong_type.status().message();

  const auto invalid = Parse("frontend:\n  window_size_px: 20\n");
  ASSERT_FALSE(invalid.ok());
  EXPECT_NE(invalid.status().message().find("window_size_px"), std::string::npos) << invalid.status().message();
}

}  // namespace
}  // namespace vio::io
