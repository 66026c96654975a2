#include "vio/io/yaml_util.h"

#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace vio::io {
namespace {

using ::testing::HasSubstr;

YamlReader Parse(const std::string& text) {
  auto node = ParseYamlString(text, "cfg.yaml");
  EXPECT_TRUE(node.ok()) << node.status().message();
  return YamlReader(node.ok() ? *node : YAML::Node(), "cfg.yaml");
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

TEST(YamlUtil, OpenCvDirectiveIsAcceptedAndLinesAreKept) {
  for (const std::string directive : {"%YAML:1.0", "%YAML 1.0"}) {
    const YamlReader yaml = Parse(directive + "\n# comment\nrate: abc\n");
    double rate = 5.0;
    const Status s = yaml.Get("rate", &rate);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.message(), "cfg.yaml:3: rate: expected a number, got 'abc'") << directive;
    EXPECT_EQ(rate, 5.0);
  }
}

TEST(YamlUtil, LoadFileReportsMissingFileAndSyntaxErrorWithLine) {
  const std::string dir = test::MakeTempDir("yaml_load");
  auto missing = LoadYamlFile(dir + "/nope.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.status().message(), HasSubstr(dir + "/nope.yaml"));

  WriteFile(dir + "/bad.yaml", "%YAML:1.0\na: 1\nb: [1, 2\nc: 3\n");
  auto bad = LoadYamlFile(dir + "/bad.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr(dir + "/bad.yaml:"));
  EXPECT_THAT(bad.status().message(), HasSubstr("YAML syntax error"));

  WriteFile(dir + "/good.yaml", "%YAML:1.0\nrate_hz: 20\n");
  auto good = LoadYamlFile(dir + "/good.yaml");
  ASSERT_TRUE(good.ok()) << good.status().message();
  int rate = 0;
  ASSERT_TRUE(YamlReader(*good, "good").Get("rate_hz", &rate).ok());
  EXPECT_EQ(rate, 20);
}

TEST(YamlUtil, TypedGettersAcceptGoodValuesAndNameBadOnes) {
  const YamlReader yaml = Parse(
      "d: 1.5e-3\ni: -7\nb: true\ns: hello\nv: [1, 2.5, 3]\n"
      "bad_i: 2.5\nbad_b: maybe\nbad_v: [1, x]\nnan: .nan\nlist_as_s: [1]\nbig: 99999999999\n");
  double d = 0;
  int i = 0;
  bool b = false;
  std::string s;
  std::vector<double> v;
  Eigen::VectorXd ev;
  ASSERT_TRUE(yaml.Get("d", &d).ok());
  ASSERT_TRUE(yaml.Get("i", &i).ok());
  ASSERT_TRUE(yaml.Get("b", &b).ok());
  ASSERT_TRUE(yaml.Get("s", &s).ok());
  ASSERT_TRUE(yaml.Get("v", &v).ok());
  ASSERT_TRUE(yaml.Get("v", &ev, 3).ok());
  EXPECT_EQ(d, 1.5e-3);
  EXPECT_EQ(i, -7);
  EXPECT_TRUE(b);
  EXPECT_EQ(s, "hello");
  EXPECT_EQ(v, (std::vector<double>{1, 2.5, 3}));
  EXPECT_EQ(ev, Eigen::Vector3d(1, 2.5, 3));

  EXPECT_EQ(yaml.Get("bad_i", &i).message(), "cfg.yaml:6: bad_i: expected an integer, got '2.5'");
  EXPECT_EQ(yaml.Get("bad_b", &b).message(), "cfg.yaml:7: bad_b: expected true or false, got 'maybe'");
  EXPECT_EQ(yaml.Get("bad_v", &v).message(), "cfg.yaml:8: bad_v: element 1: expected a number, got 'x'");
  EXPECT_EQ(yaml.Get("nan", &d).message(), "cfg.yaml:9: nan: expected a finite number, got '.nan'");
  EXPECT_EQ(yaml.Get("list_as_s", &s).message(), "cfg.yaml:10: list_as_s: expected a text value, got a list");
  EXPECT_THAT(yaml.Get("big", &i).message(), HasSubstr("cfg.yaml:11: big: integer 99999999999 is out of range"));
  EXPECT_EQ(yaml.Get("v", &ev, 4).message(), "cfg.yaml:5: v: expected 4 numbers, got 3");
  // Values are untouched by failed reads.
  EXPECT_EQ(i, -7);
  EXPECT_EQ(d, 1.5e-3);
}

TEST(YamlUtil, AbsentKeysKeepDefaultsUnlessRequired) {
  const YamlReader yaml = Parse("a: 1\n");
  double x = 4.0;
  ASSERT_TRUE(yaml.Get("x", &x).ok());
  EXPECT_EQ(x, 4.0);
  EXPECT_FALSE(yaml.Has("x"));
  EXPECT_TRUE(yaml.Has("a"));
  EXPECT_EQ(yaml.GetRequired("x", &x).message(), "cfg.yaml:1: x: required key is missing");
}

TEST(YamlUtil, ChildReadersCarryTheKeyPath) {
  const YamlReader yaml = Parse("frontend:\n  klt:\n    levels: three\nscalar: 3\n");
  const YamlReader klt = yaml.Child("frontend").Child("klt");
  int levels = 0;
  EXPECT_EQ(klt.Get("levels", &levels).message(), "cfg.yaml:3: frontend.klt.levels: expected an integer, got 'three'");

  const YamlReader absent = yaml.Child("backend");
  EXPECT_TRUE(absent.Get("levels", &levels).ok());
  EXPECT_EQ(absent.key_path(), "backend");

  const Status not_a_map = yaml.Child("scalar").Get("x", &levels);
  EXPECT_EQ(not_a_map.message(), "cfg.yaml:4: scalar: expected a mapping, got '3'");
}

TEST(YamlUtil, GetMatrixAcceptsFlatListRowListAndOpenCvMapping) {
  const YamlReader yaml = Parse(
      "flat: [1, 2, 3, 4, 5, 6]\n"
      "rows:\n  - [1, 2, 3]\n  - [4, 5, 6]\n"
      "cv:\n  rows: 2\n  cols: 3\n  dt: d\n  data: [1, 2, 3,\n         4, 5, 6]\n"
      "wrong_shape:\n  rows: 3\n  cols: 2\n  data: [1, 2, 3, 4, 5, 6]\n"
      "short: [1, 2]\n"
      "bad_cell:\n  rows: 2\n  cols: 3\n  data: [1, 2, 3, 4, y, 6]\n");
  Eigen::MatrixXd expected(2, 3);
  expected << 1, 2, 3, 4, 5, 6;
  for (const char* key : {"flat", "rows", "cv"}) {
    Eigen::MatrixXd m;
    const Status s = yaml.GetMatrix(key, 2, 3, &m);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(m, expected) << key;
  }
  Eigen::MatrixXd m;
  EXPECT_EQ(yaml.GetMatrix("wrong_shape", 2, 3, &m).message(),
            "cfg.yaml:11: wrong_shape: expected a 2x3 matrix, got 3x2");
  EXPECT_EQ(yaml.GetMatrix("short", 2, 3, &m).message(), "cfg.yaml:15: short: expected 6 numbers for 2x3, got 2");
  EXPECT_EQ(yaml.GetMatrix("bad_cell", 2, 3, &m).message(),
            "cfg.yaml:19: bad_cell.data: element 4: expected a number, got 'y'");
}

TEST(YamlUtil, CheckKnownKeysNamesTheTypo) {
  const YamlReader yaml = Parse("alpha: 1\nbetta: 2\n");
  EXPECT_TRUE(yaml.CheckKnownKeys({"alpha", "betta"}).ok());
  const Status s = yaml.CheckKnownKeys({"alpha", "beta"});
  EXPECT_EQ(s.message(), "cfg.yaml:2: betta: unknown key (known: alpha, beta)");
  EXPECT_TRUE(yaml.Child("absent").CheckKnownKeys({}).ok());
}

}  // namespace
}  // namespace vio::io
