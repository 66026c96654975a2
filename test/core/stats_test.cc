// Percentile and Median: numpy's linear interpolation between order statistics.

#include "vio/core/stats.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace vio {
namespace {

TEST(Stats, PercentileInterpolatesBetweenOrderStatistics) {
  const std::vector<double> v = {7.0, 1.0, 3.0, 2.0, 5.0};  // sorted: 1 2 3 5 7
  EXPECT_DOUBLE_EQ(Percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 1.0), 7.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.25), 2.0);
  // Position 0.9 * 4 = 3.6: 5 + 0.6 * (7 - 5).
  EXPECT_DOUBLE_EQ(Percentile(v, 0.9), 6.2);
  EXPECT_DOUBLE_EQ(Percentile({4.0}, 0.37), 4.0);
}

TEST(Stats, PercentileClampsQAndIsNanWhenEmpty) {
  EXPECT_TRUE(std::isnan(Percentile({}, 0.5)));
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_DOUBLE_EQ(Percentile({1.0, 2.0, 7.0}, -0.5), 1.0);
  EXPECT_DOUBLE_EQ(Percentile({1.0, 2.0, 7.0}, 1.5), 7.0);
}

TEST(Stats, MedianAveragesTheMiddlePairOfAnEvenCount) {
  EXPECT_DOUBLE_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4.0, 1.0, 2.0, 10.0}), 3.0);
  EXPECT_DOUBLE_EQ(Median({1.0, 2.0}), 1.5);
}

}  // namespace
}  // namespace vio
