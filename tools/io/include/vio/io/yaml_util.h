#pragma once
// YAML configuration helpers: every error names the source file, the key path and the line.

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "vio/core/status.h"

namespace vio::io {

/// Parses a YAML file. A leading "%YAML:1.0" directive (OpenCV, EuRoC) is accepted.
StatusOr<YAML::Node> LoadYamlFile(const std::string& path);
/// `source` names the text in messages (a file path or "<string>").
StatusOr<YAML::Node> ParseYamlString(const std::string& text, const std::string& source);

/// Typed access to a YAML mapping. Messages read "<source>:<line>: <key.path>: <what is wrong>".
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string source, std::string key_path = "");

  bool Has(const std::string& key) const;
  /// Sub-mapping `key`; an absent key gives an empty reader (all fields keep their defaults).
  YamlReader Child(const std::string& key) const;

  /// Optional fields: absent keeps *value; present but wrong type is an error.
  Status Get(const std::string& key, double* value) const;
  Status Get(const std::string& key, int* value) const;
  Status Get(const std::string& key, bool* value) const;
  Status Get(const std::string& key, std::string* value) const;
  Status Get(const std::string& key, std::vector<double>* value) const;
  /// Fixed-size vector (e.g. 3 for a translation) or any size when `expected_size` < 0.
  Status Get(const std::string& key, Eigen::VectorXd* value, int expected_size = -1) const;
  /// Row-major matrix written as a flat list, as a list of rows (Kalibr's T_cam_imu) or as an
  /// OpenCV/EuRoC {rows, cols, data} mapping. `rows` and `cols` must be > 0.
  Status GetMatrix(const std::string& key, int rows, int cols, Eigen::MatrixXd* value) const;

  /// Required variant: absent is an error.
  template <typename T>
  Status GetRequired(const std::string& key, T* value) const {
    if (!Has(key)) return Error(key, "required key is missing");
    return Get(key, value);
  }

  /// Errors for keys present in the mapping but not listed (catches typos).
  Status CheckKnownKeys(const std::vector<std::string>& known) const;

  /// Error message for `key` in this reader's source, with line when known.
  Status Error(const std::string& key, const std::string& what) const;

  const YAML::Node& node() const { return node_; }
  const std::string& source() const { return source_; }
  const std::string& key_path() const { return key_path_; }

 private:
  std::string FullKey(const std::string& key) const;

  YAML::Node node_;
  std::string source_;
  std::string key_path_;
};

/// An enum written as a string: absent keeps *value; `parse` (name -> StatusOr<Enum>) rejects
/// unknown names, and the error names file, line and key.
template <typename Enum, typename Parse>
Status ReadEnum(const YamlReader& reader, const char* key, Parse parse, Enum* value) {
  if (!reader.Has(key)) return Status::Ok();
  std::string name;
  if (Status s = reader.Get(key, &name); !s.ok()) return s;
  const StatusOr<Enum> parsed = parse(name);
  if (!parsed.ok()) return reader.Error(key, parsed.status().message());
  *value = *parsed;
  return Status::Ok();
}

}  // namespace vio::io
