#pragma once
// A small JSON document builder and writer for the tools' summary.json files.
//
// Numbers: integers are written exactly; doubles in the shortest form that reads back to the same
// double; NaN and infinities become null (JSON has no such numbers). Object keys keep insertion
// order. Strings are taken as UTF-8 and escaped.

#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "vio/core/status.h"

namespace vio::io {

class Json {
 public:
  enum class Type { kNull, kBool, kInteger, kDouble, kString, kArray, kObject };

  /// null.
  Json() = default;
  Json(std::nullptr_t) {}                                 // NOLINT: implicit by design, like the constructors below
  Json(bool value) : type_(Type::kBool), bool_(value) {}  // NOLINT
  Json(double value) : type_(Type::kDouble), double_(value) {}                  // NOLINT
  Json(const char* value) : type_(Type::kString), string_(value) {}             // NOLINT
  Json(std::string value) : type_(Type::kString), string_(std::move(value)) {}  // NOLINT
  /// Any integer type except bool; unsigned values above INT64_MAX are stored as double.
  template <typename T, typename = std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>>>
  Json(T value) {  // NOLINT
    if constexpr (std::is_unsigned_v<T>) {
      if (static_cast<std::uint64_t>(value) > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        type_ = Type::kDouble;
        double_ = static_cast<double>(value);
        return;
      }
    }
    type_ = Type::kInteger;
    integer_ = static_cast<std::int64_t>(value);
  }
  /// Array of numbers, e.g. a position or a quaternion (order as given).
  static Json Array(const std::vector<double>& values = {});
  static Json Object();

  Type type() const { return type_; }

  /// Object only: sets `key`, replacing an existing value in place. Returns *this for chaining.
  Json& Set(const std::string& key, Json value);
  /// Array only: appends `value`. Returns *this for chaining.
  Json& Append(Json value);

  /// Object only: the value of `key`, or nullptr.
  const Json* Find(const std::string& key) const;
  /// Array or object element count; 0 for scalars.
  size_t size() const { return items_.size(); }

  /// Serializes; `indent` > 0 pretty-prints with that many spaces per level, 0 writes one line.
  std::string Dump(int indent = 2) const;

 private:
  void DumpTo(std::string* out, int indent, int depth) const;

  Type type_ = Type::kNull;
  bool bool_ = false;
  std::int64_t integer_ = 0;
  double double_ = 0.0;
  std::string string_;
  std::vector<Json> items_;        ///< Array elements or object values.
  std::vector<std::string> keys_;  ///< Object keys, parallel to items_.
};

/// Writes `value.Dump()` plus a newline to `path`.
Status WriteJsonFile(const std::string& path, const Json& value);

}  // namespace vio::io
