#include "vio/core/status.h"

#include <string>

#include <gtest/gtest.h>

namespace vio {
namespace {

TEST(Status, OkHasNoCodeOrMessage) {
  const Status ok = Status::Ok();
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ok.code(), StatusCode::kOk);
  EXPECT_TRUE(ok.message().empty());
}

TEST(Status, ErrorsCarryTheirCodeBesideTheMessage) {
  const Status bad = Status::Error("frontend.max_features must be > 0");
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.message(), "frontend.max_features must be > 0");
  EXPECT_EQ(Status::Error("IMU has not arrived", StatusCode::kUnavailable).code(), StatusCode::kUnavailable);
  EXPECT_EQ(Status::Error("estimator failed", StatusCode::kFailed).code(), StatusCode::kFailed);
  EXPECT_STREQ(ToString(StatusCode::kUnavailable), "unavailable");
}

TEST(Status, StatusOrKeepsTheCode) {
  const StatusOr<int> later = Status::Error("retry later", StatusCode::kUnavailable);
  ASSERT_FALSE(later.ok());
  EXPECT_EQ(later.status().code(), StatusCode::kUnavailable);
  const StatusOr<int> value = 3;
  EXPECT_EQ(value.status().code(), StatusCode::kOk);
}

TEST(StatusDeathTest, AnErrorNeedsAnErrorCode) {
  EXPECT_DEATH(Status::Error("no code", StatusCode::kOk), "error code");
}

}  // namespace
}  // namespace vio
