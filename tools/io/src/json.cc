#include "vio/io/json.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <glog/logging.h>

namespace vio::io {
namespace {

void AppendEscaped(const std::string& text, std::string* out) {
  out->push_back('"');
  for (const char c : text) {
    switch (c) {
      case '"': *out += "\\\""; break;
      case '\\': *out += "\\\\"; break;
      case '\b': *out += "\\b"; break;
      case '\f': *out += "\\f"; break;
      case '\n': *out += "\\n"; break;
      case '\r': *out += "\\r"; break;
      case '\t': *out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", static_cast<unsigned>(c));
          *out += buffer;
        } else {
          out->push_back(c);
        }
    }
  }
  out->push_back('"');
}

void AppendDouble(double value, std::string* out) {
  if (!std::isfinite(value)) {
    *out += "null";
    return;
  }
  // to_chars without a precision gives the shortest text that parses back to the same double.
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  CHECK(result.ec == std::errc());
  out->append(buffer.data(), result.ptr);
}

void AppendNewline(int indent, int depth, std::string* out) {
  if (indent <= 0) return;
  out->push_back('\n');
  out->append(static_cast<size_t>(indent) * static_cast<size_t>(depth), ' ');
}

}  // namespace

Json Json::Array(const std::vector<double>& values) {
  Json json;
  json.type_ = Type::kArray;
  for (const double value : values) json.items_.emplace_back(value);
  return json;
}

Json Json::Object() {
  Json json;
  json.type_ = Type::kObject;
  return json;
}

Json& Json::Set(const std::string& key, Json value) {
  CHECK(type_ == Type::kObject) << "Json::Set on a non-object";
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) {
      items_[i] = std::move(value);
      return *this;
    }
  }
  keys_.push_back(key);
  items_.push_back(std::move(value));
  return *this;
}

Json& Json::Append(Json value) {
  CHECK(type_ == Type::kArray) << "Json::Append on a non-array";
  items_.push_back(std::move(value));
  return *this;
}

const Json* Json::Find(const std::string& key) const {
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) return &items_[i];
  }
  return nullptr;
}

std::string Json::Dump(int indent) const {
  std::string out;
  DumpTo(&out, indent, 0);
  return out;
}

void Json::DumpTo(std::string* out, int indent, int depth) const {
  switch (type_) {
    case Type::kNull: *out += "null"; return;
    case Type::kBool: *out += bool_ ? "true" : "false"; return;
    case Type::kInteger: *out += std::to_string(integer_); return;
    case Type::kDouble: AppendDouble(double_, out); return;
    case Type::kString: AppendEscaped(string_, out); return;
    case Type::kArray:
    case Type::kObject: break;
  }
  const bool is_object = type_ == Type::kObject;
  out->push_back(is_object ? '{' : '[');
  for (size_t i = 0; i < items_.size(); ++i) {
    if (i > 0) out->push_back(',');
    AppendNewline(indent, depth + 1, out);
    if (is_object) {
      AppendEscaped(keys_[i], out);
      *out += indent > 0 ? ": " : ":";
    }
    items_[i].DumpTo(out, indent, depth + 1);
  }
  if (!items_.empty()) AppendNewline(indent, depth, out);
  out->push_back(is_object ? '}' : ']');
}

Status WriteJsonFile(const std::string& path, const Json& value) {
  std::ofstream out(path);
  if (!out) return Status::Error(path + ": cannot open for writing");
  out << value.Dump() << '\n';
  out.close();
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

}  // namespace vio::io
