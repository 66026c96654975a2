// Every field of every options struct is in its YAML table: a field left out of a table could not
// be set from a config file, and ShippedConfigHoldsExactlyTheCodeDefaults would not notice (the
// table drives both reading and writing). The fields are read from the options headers: each
// member with a default (`type name = value;`) of each struct there.

#include <algorithm>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vio/io/options_pipeline.h"

namespace vio::io {
namespace {

/// Struct name -> the names of its members that have a default value, in declaration order.
std::map<std::string, std::vector<std::string>> FieldsWithDefaults(const std::string& header) {
  std::ifstream in(header);
  EXPECT_TRUE(in) << header;
  std::stringstream text;
  text << in.rdbuf();
  const std::regex struct_begin(R"(^struct (\w+) \{)");
  const std::regex field(R"(^  [\w:<>, ]+ (\w+) = [^;]+;)");
  std::map<std::string, std::vector<std::string>> out;
  std::string current;
  std::string line;
  while (std::getline(text, line)) {
    std::smatch m;
    if (std::regex_search(line, m, struct_begin)) {
      current = m[1];
      out[current];
    } else if (line.rfind("};", 0) == 0) {
      current.clear();
    } else if (!current.empty() && std::regex_search(line, m, field)) {
      out[current].push_back(m[1]);
    }
  }
  return out;
}

/// Every mapping in `node` and below.
void CollectMaps(const YAML::Node& node, std::vector<std::set<std::string>>* maps) {
  if (!node.IsMap()) return;
  std::set<std::string> keys;
  for (const auto& entry : node) {
    keys.insert(entry.first.as<std::string>());
    CollectMaps(entry.second, maps);
  }
  maps->push_back(std::move(keys));
}

TEST(OptionsFields, EveryFieldOfEveryOptionsStructIsInItsYamlTable) {
  const YAML::Node all = PipelineOptionsToYaml(PipelineOptions());
  const std::string root = VIO_SOURCE_DIR;
  const std::vector<std::pair<std::string, std::string>> sections = {
      {"frontend", root + "/frontend/include/vio/frontend/options.h"},
      {"initializer", root + "/initializer/include/vio/initializer/options.h"},
      {"backend", root + "/backend/window/include/vio/backend/options.h"},
      {"msckf", root + "/backend/msckf/include/vio/msckf/options.h"},
  };
  int structs_checked = 0;
  for (const auto& [section, header] : sections) {
    std::vector<std::set<std::string>> maps;
    CollectMaps(all[section], &maps);
    for (const auto& [name, fields] : FieldsWithDefaults(header)) {
      if (fields.empty()) continue;  // an aggregate of sections
      ++structs_checked;
      // The struct's mapping is the one holding most of its fields; it must hold all of them.
      const std::set<std::string>* best = nullptr;
      size_t best_count = 0;
      for (const std::set<std::string>& keys : maps) {
        size_t count = 0;
        for (const std::string& f : fields) count += keys.count(f);
        if (count > best_count) {
          best = &keys;
          best_count = count;
        }
      }
      ASSERT_NE(best, nullptr) << section << ": no mapping holds any field of " << name;
      for (const std::string& f : fields) {
        EXPECT_EQ(best->count(f), 1u) << name << "::" << f << " (" << header << ") is not in the `" << section
                                      << ":` YAML table, so no config file can set it";
      }
    }
  }
  // The parse found the structs (a header layout change must not make this test vacuous).
  EXPECT_GE(structs_checked, 8);
}

TEST(OptionsFields, EveryTopLevelFieldOfPipelineOptionsIsATopLevelKey) {
  // PipelineOptions' own fields with a default (the estimator choice) are top-level keys; its
  // sections are checked above.
  const YAML::Node all = PipelineOptionsToYaml(PipelineOptions());
  const std::string header = std::string(VIO_SOURCE_DIR) + "/backend/pipeline/include/vio/backend/pipeline_options.h";
  const std::map<std::string, std::vector<std::string>> structs = FieldsWithDefaults(header);
  ASSERT_EQ(structs.count("PipelineOptions"), 1u) << header;
  const std::vector<std::string>& fields = structs.at("PipelineOptions");
  EXPECT_NE(std::find(fields.begin(), fields.end(), "estimator"), fields.end()) << "the header parse found no field";
  for (const std::string& f : fields) {
    EXPECT_TRUE(all[f] && all[f].IsScalar()) << "PipelineOptions::" << f << " (" << header
                                             << ") is not a top-level key of the YAML, so no config file can set it";
  }
}

/// The words of `field` ('_'-separated) appear in `key` in order: the imu: keys name the section's
/// role, e.g. ImuNoiseScale::gyro_noise_density is `gyro_noise_density_scale`, ImuRange::gyro_rad_s
/// is `gyro_range_rad_s`.
bool KeyNamesField(const std::string& key, const std::string& field) {
  std::istringstream key_words(key);
  std::istringstream field_words(field);
  std::string k;
  std::string f;
  while (std::getline(field_words, f, '_')) {
    bool found = false;
    while (!found && std::getline(key_words, k, '_')) found = k == f;
    if (!found) return false;
  }
  return true;
}

TEST(OptionsFields, TheImuRecoveryAndStagingSectionsHoldEveryFieldOfTheirStructs) {
  const YAML::Node all = PipelineOptionsToYaml(PipelineOptions());
  const std::string header = std::string(VIO_SOURCE_DIR) + "/backend/pipeline/include/vio/backend/pipeline_options.h";
  const std::map<std::string, std::vector<std::string>> structs = FieldsWithDefaults(header);
  const std::vector<std::pair<std::string, std::vector<std::string>>> sections = {
      {"imu", {"ImuNoiseScale", "ImuRange"}}, {"recovery", {"RecoveryOptions"}}, {"staging", {"StagingOptions"}}};
  for (const auto& [section, names] : sections) {
    ASSERT_TRUE(all[section] && all[section].IsMap()) << section;
    size_t num_fields = 0;
    for (const std::string& name : names) {
      ASSERT_EQ(structs.count(name), 1u) << name << " in " << header;
      const std::vector<std::string>& fields = structs.at(name);
      EXPECT_FALSE(fields.empty()) << "the header parse found no field of " << name;
      num_fields += fields.size();
      for (const std::string& f : fields) {
        bool named = false;
        for (const auto& entry : all[section]) named = named || KeyNamesField(entry.first.as<std::string>(), f);
        EXPECT_TRUE(named) << name << "::" << f << " (" << header << ") is not in the `" << section
                           << ":` YAML table, so no config file can set it";
      }
    }
    // One key per field: no field is reached only through another's key.
    EXPECT_EQ(all[section].size(), num_fields) << section;
  }
}

TEST(OptionsFields, AKeyNamesAFieldWhenItHoldsTheFieldsWordsInOrder) {
  EXPECT_TRUE(KeyNamesField("gyro_range_rad_s", "gyro_rad_s"));
  EXPECT_TRUE(KeyNamesField("gyro_noise_density_scale", "gyro_noise_density"));
  EXPECT_TRUE(KeyNamesField("max_carry_s", "max_carry_s"));
  EXPECT_FALSE(KeyNamesField("gyro_random_walk_scale", "gyro_noise_density"));
  EXPECT_FALSE(KeyNamesField("rad_s_gyro", "gyro_rad_s"));
}

TEST(OptionsFields, TheHeaderParseFindsFieldsAndSkipsSections) {
  const std::map<std::string, std::vector<std::string>> backend =
      FieldsWithDefaults(std::string(VIO_SOURCE_DIR) + "/backend/window/include/vio/backend/options.h");
  ASSERT_EQ(backend.count("EstimatorOptions"), 1u);
  const std::vector<std::string>& estimator = backend.at("EstimatorOptions");
  EXPECT_NE(std::find(estimator.begin(), estimator.end(), "window_size"), estimator.end());
  EXPECT_NE(std::find(estimator.begin(), estimator.end(), "robust_loss"), estimator.end());
  EXPECT_TRUE(backend.at("BackendOptions").empty());
  // Fields after a section comment inside a struct (the MSCKF's zero-velocity update) are found too.
  const std::map<std::string, std::vector<std::string>> msckf =
      FieldsWithDefaults(std::string(VIO_SOURCE_DIR) + "/backend/msckf/include/vio/msckf/options.h");
  ASSERT_EQ(msckf.count("MsckfOptions"), 1u);
  const std::vector<std::string>& filter = msckf.at("MsckfOptions");
  for (const char* f : {"zupt_enabled", "zupt_max_disparity_px", "zupt_min_features", "zupt_chi2_probability",
                        "zupt_velocity_sigma_m_s", "max_imu_gap_s"}) {
    EXPECT_NE(std::find(filter.begin(), filter.end(), f), filter.end()) << f;
  }
}

}  // namespace
}  // namespace vio::io
