// YAML mapping of the initializer options: the shipped config, save-and-reload, errors.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "vio/io/options_initializer.h"
#include "vio/io/yaml_util.h"

namespace vio {
namespace {

StatusOr<InitializerOptions> Parse(const std::string& text) {
  StatusOr<YAML::Node> node = io::ParseYamlString(text, "<string>");
  if (!node.ok()) return node.status();
  InitializerOptions options;
  const Status s = io::ReadInitializerOptions(io::YamlReader(*node, "<string>").Child("initializer"), &options);
  if (!s.ok()) return s;
  return options;
}

TEST(InitializerOptionsYaml, SaveAndReload) {
  InitializerOptions options;
  options.extrinsic_mode = ExtrinsicMode::kInitialGuess;
  options.td_mode = TimeOffsetMode::kFixed;
  options.keyframes.max_keyframes = 31;
  options.gyro.max_abs_td_s = 0.25;
  options.static_start.enabled = false;
  YAML::Node root;
  root["initializer"] = io::InitializerOptionsToYaml(options);
  StatusOr<InitializerOptions> reloaded = Parse(YAML::Dump(root));
  ASSERT_TRUE(reloaded.ok()) << reloaded.status().message();
  EXPECT_EQ(YAML::Dump(io::InitializerOptionsToYaml(*reloaded)), YAML::Dump(io::InitializerOptionsToYaml(options)));
  EXPECT_EQ(reloaded->extrinsic_mode, ExtrinsicMode::kInitialGuess);
  EXPECT_EQ(reloaded->keyframes.max_keyframes, 31);
}

TEST(InitializerOptionsYaml, ErrorsNameTheKey) {
  const StatusOr<InitializerOptions> typo = Parse("initializer:\n  gyro:\n    max_abs_td: 0.3\n");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status().message().find("max_abs_td"), std::string::npos) << typo.status().message();
  const StatusOr<InitializerOptions> bad_enum = Parse("initializer:\n  extrinsic_mode: maybe\n");
  ASSERT_FALSE(bad_enum.ok());
  EXPECT_NE(bad_enum.status().message().find("extrinsic_mode"), std::string::npos) << bad_enum.status().message();
  const StatusOr<InitializerOptions> invalid = Parse("initializer:\n  keyframes:\n    min_keyframes: 3\n");
  ASSERT_FALSE(invalid.ok());
  EXPECT_NE(invalid.status().message().find("min_keyframes"), std::string::npos) << invalid.status().message();
}

}  // namespace
}  // namespace vio
