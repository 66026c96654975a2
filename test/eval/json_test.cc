// The summary.json writer: structure, escaping, number precision, NaN.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vio/io/json.h"

namespace vio::io {
namespace {

TEST(Json, WritesNestedStructuresInInsertionOrder) {
  Json json = Json::Object();
  json.Set("name", "run").Set("count", 3).Set("ok", true).Set("none", nullptr);
  json.Set("position", Json::Array({1.0, -2.5, 0.0}));
  json.Set("empty", Json::Array()).Set("nested", Json::Object().Set("a", Json::Array().Append("x").Append(1)));
  json.Set("count", 4);  // replaces in place
  EXPECT_EQ(json.Dump(0), R"({"name":"run","count":4,"ok":true,"none":null,"position":[1,-2.5,0],"empty":[],)"
                          R"("nested":{"a":["x",1]}})");
  EXPECT_EQ(Json::Object().Set("a", Json::Array({1.0})).Dump(2), "{\n  \"a\": [\n    1\n  ]\n}");
  ASSERT_NE(json.Find("ok"), nullptr);
  EXPECT_EQ(json.Find("ok")->type(), Json::Type::kBool);
  EXPECT_EQ(json.Find("missing"), nullptr);
  EXPECT_EQ(json.size(), 7u);
}

TEST(Json, EscapesStrings) {
  EXPECT_EQ(Json("a\"b\\c\nd\te\x01 f/\xc3\xa9").Dump(), R"("a\"b\\c\nd\te\u0001 f/)"
                                                         "\xc3\xa9\"");
  EXPECT_EQ(Json::Object().Set("k\"ey", 1).Dump(0), R"({"k\"ey":1})");
}

TEST(Json, NumbersKeepFullPrecisionAndNonFiniteBecomesNull) {
  for (const double value : {0.1, 1.0 / 3.0, 1403715273.262142976, 6.02214076e23, -1e-300, 5e-324}) {
    const std::string text = Json(value).Dump();
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), value) << text;
  }
  EXPECT_EQ(Json(0.052102).Dump(), "0.052102");
  EXPECT_EQ(Json(std::numeric_limits<double>::quiet_NaN()).Dump(), "null");
  EXPECT_EQ(Json(-std::numeric_limits<double>::infinity()).Dump(), "null");
  EXPECT_EQ(Json(std::int64_t{1403715273262142976}).Dump(), "1403715273262142976");
  EXPECT_EQ(Json(std::numeric_limits<std::int64_t>::min()).Dump(), "-9223372036854775808");
  EXPECT_EQ(Json(std::size_t{7}).Dump(), "7");
  EXPECT_EQ(Json(std::numeric_limits<std::uint64_t>::max()).Dump(), "18446744073709551616");
}

TEST(Json, WritesFiles) {
  const std::string dir = test::MakeTempDir("json");
  ASSERT_TRUE(WriteJsonFile(dir + "/summary.json", Json::Object().Set("ate_rmse_m", 0.5)).ok());
  std::ifstream in(dir + "/summary.json");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "{\n  \"ate_rmse_m\": 0.5\n}\n");
  const Status bad = WriteJsonFile(dir + "/no/such/dir/summary.json", Json());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find(dir + "/no/such/dir/summary.json"), std::string::npos);
}

}  // namespace
}  // namespace vio::io
