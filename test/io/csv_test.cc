#include "vio/io/csv.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace vio::io {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(Csv, SplitsOnDelimiterKeepingEmptyFieldsAndTrimming) {
  EXPECT_THAT(SplitCsvLine(" a , b,,c \r", ','), ElementsAre("a", "b", "", "c"));
  EXPECT_THAT(SplitCsvLine("x", ','), ElementsAre("x"));
  EXPECT_THAT(SplitCsvLine("1.0  2\t3   4 \r", ' '), ElementsAre("1.0", "2", "3", "4"));
  EXPECT_TRUE(SplitCsvLine("   ", ' ').empty());
}

TEST(Csv, ParsesWholeNumbersOnly) {
  std::int64_t i = 0;
  EXPECT_TRUE(ParseInt64("1403715273262142976", &i));
  EXPECT_EQ(i, 1403715273262142976);
  EXPECT_TRUE(ParseInt64("-5", &i));
  EXPECT_EQ(i, -5);
  EXPECT_TRUE(ParseInt64("+7", &i));
  EXPECT_EQ(i, 7);
  for (const char* bad : {"", "1.0", "1e3", "12a", " 1", "99999999999999999999", "+", "--1"}) {
    EXPECT_FALSE(ParseInt64(bad, &i)) << bad;
  }
  double d = 0;
  EXPECT_TRUE(ParseDouble("-1.5e-3", &d));
  EXPECT_EQ(d, -1.5e-3);
  EXPECT_TRUE(ParseDouble("+2", &d));
  EXPECT_EQ(d, 2.0);
  EXPECT_TRUE(ParseDouble("nan", &d));
  EXPECT_TRUE(std::isnan(d));
  EXPECT_TRUE(ParseDouble(".inf", &d));
  EXPECT_TRUE(std::isinf(d));
  for (const char* bad : {"", "abc", "1.0x", "1,5", "0x1p3", "1e999"}) {
    EXPECT_FALSE(ParseDouble(bad, &d)) << bad;
  }
}

TEST(Csv, FormatDoubleRoundTripsExactly) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int i = 0; i < 1000; ++i) {
    const int e = exponent(rng);  // drawn first, each draw its own statement (see test/draw.h)
    const double value = std::ldexp(mantissa(rng), e);
    double back = 0;
    ASSERT_TRUE(ParseDouble(FormatDouble(value), &back)) << FormatDouble(value);
    EXPECT_EQ(back, value);
  }
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(20.0), "20");
  EXPECT_EQ(FormatDouble(std::numeric_limits<double>::denorm_min()), "5e-324");
}

TEST(Csv, FileReaderSkipsCommentsAndBlankLinesAndCountsLines) {
  const std::string dir = test::MakeTempDir("csv_file");
  const std::string path = dir + "/f.csv";
  {
    std::ofstream out(path, std::ios::binary);
    out << "\xEF\xBB\xBF# t, x\r\n\r\n1,2\r\n# later comment\n  \n3,4";
  }
  auto file = CsvFile::Open(path);
  ASSERT_TRUE(file.ok()) << file.status().message();
  CsvRow row;
  ASSERT_TRUE(file->Next(&row));
  EXPECT_EQ(row.line, 3);
  EXPECT_THAT(row.fields, ElementsAre("1", "2"));
  EXPECT_FALSE(row.unterminated);
  ASSERT_TRUE(file->Next(&row));
  EXPECT_EQ(row.line, 6);
  EXPECT_THAT(row.fields, ElementsAre("3", "4"));
  EXPECT_TRUE(row.unterminated);  // the file ends without a line end
  EXPECT_FALSE(file->Next(&row));
  EXPECT_TRUE(file->status().ok());
  EXPECT_THAT(file->header(), ElementsAre("t", "x"));

  auto missing = CsvFile::Open(dir + "/none.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.status().message(), HasSubstr(dir + "/none.csv: cannot open"));
  EXPECT_EQ(RowProblem("f.csv", 3, "x", "bad"), "f.csv:3: x: bad");
}

TEST(ParseNumberList, ReadsCommaSeparatedFiniteNumbers) {
  const StatusOr<std::vector<double>> numbers = ParseNumberList(" -100, 0 ,+50.5", "--time_shifts_ms");
  ASSERT_TRUE(numbers.ok()) << numbers.status().message();
  EXPECT_EQ(*numbers, (std::vector<double>{-100.0, 0.0, 50.5}));
  EXPECT_TRUE(ParseNumberList("", "--x")->empty());
}

TEST(ParseNumberList, NamesTheFlagAndTheBadItem) {
  for (const char* text : {"1,abc", "1,,2", "nan", "5ms"}) {
    const StatusOr<std::vector<double>> numbers = ParseNumberList(text, "--time_shifts_ms");
    ASSERT_FALSE(numbers.ok()) << text;
    EXPECT_NE(numbers.status().message().find("--time_shifts_ms"), std::string::npos) << numbers.status().message();
  }
  EXPECT_NE(ParseNumberList("1,abc", "--x").status().message().find("'abc'"), std::string::npos);
}

}  // namespace
}  // namespace vio::io
