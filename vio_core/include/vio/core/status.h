#pragma once
// Error channel for bad input, bad configuration and failed estimation, each with its StatusCode.
// Broken invariants use glog's CHECK instead; library code never exits the process.

#include <optional>
#include <string>
#include <utility>

#include <glog/logging.h>

namespace vio {

/// What kind of error a Status carries, so that a caller can react without reading the text.
enum class StatusCode {
  kOk,
  kInvalidArgument,  ///< Bad input or configuration: the same call cannot succeed.
  kUnavailable,      ///< Not possible yet (e.g. the IMU for the frame has not arrived): retry later.
  kFailed,           ///< The estimation failed (e.g. the estimator lost track): reset and start over.
};

/// "ok" / "invalid_argument" / "unavailable" / "failed".
inline const char* ToString(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidArgument: return "invalid_argument";
    case StatusCode::kUnavailable: return "unavailable";
    case StatusCode::kFailed: return "failed";
  }
  return "unknown";
}

class Status {
 public:
  static Status Ok() { return Status(); }
  /// An error; most are bad input, the default code.
  static Status Error(std::string message, StatusCode code = StatusCode::kInvalidArgument) {
    CHECK(code != StatusCode::kOk) << "an error needs an error code";
    return Status(std::move(message), code);
  }

  bool ok() const { return !message_.has_value(); }
  StatusCode code() const { return code_; }
  /// Empty when ok().
  const std::string& message() const {
    static const std::string kEmpty;
    return message_ ? *message_ : kEmpty;
  }

 private:
  Status() = default;
  Status(std::string message, StatusCode code) : message_(std::move(message)), code_(code) {}
  std::optional<std::string> message_;
  StatusCode code_ = StatusCode::kOk;
};

/// A value or the error that prevented it.
template <typename T>
class StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)), status_(Status::Ok()) {}  // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {                  // NOLINT: implicit by design
    CHECK(!status_.ok()) << "StatusOr built from an ok Status without a value";
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  const T& value() const& {
    CHECK(ok()) << status_.message();
    return *value_;
  }
  T& value() & {
    CHECK(ok()) << status_.message();
    return *value_;
  }
  T&& value() && {
    CHECK(ok()) << status_.message();
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace vio
