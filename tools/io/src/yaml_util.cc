#include "vio/io/yaml_util.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "vio/io/csv.h"

namespace vio::io {
namespace {

/// OpenCV writes "%YAML:1.0" as its first line, which is not a valid YAML directive. The line is
/// blanked rather than removed so that parse errors keep the file's line numbers.
void BlankLeadingYamlDirective(std::string* text) {
  if (text->rfind("%YAML", 0) != 0) return;
  const size_t end = text->find('\n');
  text->replace(0, end == std::string::npos ? text->size() : end, "");
}

/// "<source>:<line>" with the 1-based line of `mark`, or just "<source>" when the mark is unknown.
std::string Where(const std::string& source, const YAML::Mark& mark) {
  if (mark.is_null()) return source;
  return source + ":" + std::to_string(mark.line + 1);
}

std::string Quote(const std::string& text) { return "'" + text + "'"; }

/// Short description of a node for "expected X, got Y" messages.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar: return Quote(node.Scalar());
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Undefined: break;
  }
  return "an undefined value";
}

/// The key node and the value of `key` in `map`; false when absent. The key node carries the line
/// users look at, which for a block value (a nested mapping) is one line above the value's.
bool FindKey(const YAML::Node& map, const std::string& key, YAML::Node* key_node, YAML::Node* value) {
  if (!map.IsMap()) return false;
  for (const auto& entry : map) {
    if (entry.first.IsScalar() && entry.first.Scalar() == key) {
      *key_node = entry.first;
      *value = entry.second;
      return true;
    }
  }
  return false;
}

/// Parses a scalar node as a finite double; `what` receives the reason on failure.
bool ScalarToDouble(const YAML::Node& node, double* value, std::string* what) {
  if (!node.IsScalar() || !ParseDouble(node.Scalar(), value)) {
    *what = "expected a number, got " + Describe(node);
    return false;
  }
  if (!std::isfinite(*value)) {
    *what = "expected a finite number, got " + Describe(node);
    return false;
  }
  return true;
}

}  // namespace

StatusOr<YAML::Node> ParseYamlString(const std::string& text, const std::string& source) {
  std::string cleaned = text;
  BlankLeadingYamlDirective(&cleaned);
  try {
    return YAML::Load(cleaned);
  } catch (const YAML::Exception& e) {
    return Status::Error(Where(source, e.mark) + ": YAML syntax error: " + e.msg);
  }
}

StatusOr<YAML::Node> LoadYamlFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open YAML file: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::Error(path + ": read error");
  return ParseYamlString(text.str(), path);
}

YamlReader::YamlReader(const YAML::Node& node, std::string source, std::string key_path)
    : node_(node), source_(std::move(source)), key_path_(std::move(key_path)) {}

bool YamlReader::Has(const std::string& key) const {
  YAML::Node key_node, value;
  return FindKey(node_, key, &key_node, &value);
}

YamlReader YamlReader::Child(const std::string& key) const {
  YAML::Node key_node, value;
  if (!FindKey(node_, key, &key_node, &value)) return YamlReader(YAML::Node(), source_, FullKey(key));
  return YamlReader(value, source_, FullKey(key));
}

std::string YamlReader::FullKey(const std::string& key) const {
  return key_path_.empty() ? key : key_path_ + "." + key;
}

Status YamlReader::Error(const std::string& key, const std::string& what) const {
  YAML::Node key_node, value;
  YAML::Mark mark = YAML::Mark::null_mark();
  if (FindKey(node_, key, &key_node, &value)) {
    mark = key_node.Mark();
  } else if (node_.IsDefined() && !node_.IsNull()) {
    mark = node_.Mark();
  }
  return Status::Error(Where(source_, mark) + ": " + FullKey(key) + ": " + what);
}

namespace {

/// Common front of every getter: finds `key`; `*found` is false when it is absent (not an error).
/// A reader whose node is neither a mapping nor empty cannot hold keys: that is an error.
Status Lookup(const YamlReader& reader, const std::string& key, YAML::Node* value, bool* found) {
  const YAML::Node& node = reader.node();
  *found = false;
  if (!node.IsDefined() || node.IsNull()) return Status::Ok();
  if (!node.IsMap()) {
    return Status::Error(Where(reader.source(), node.Mark()) + ": " +
                         (reader.key_path().empty() ? std::string("<document>") : reader.key_path()) +
                         ": expected a mapping, got " + Describe(node));
  }
  YAML::Node key_node;
  *found = FindKey(node, key, &key_node, value);
  return Status::Ok();
}

/// Reads a list of finite numbers; error names the offending index.
Status SequenceToDoubles(const YamlReader& reader, const std::string& key, const YAML::Node& node,
                         std::vector<double>* values) {
  if (!node.IsSequence()) return reader.Error(key, "expected a list of numbers, got " + Describe(node));
  std::vector<double> parsed;
  parsed.reserve(node.size());
  for (size_t i = 0; i < node.size(); ++i) {
    double v = 0.0;
    std::string what;
    if (!ScalarToDouble(node[i], &v, &what)) {
      return reader.Error(key, "element " + std::to_string(i) + ": " + what);
    }
    parsed.push_back(v);
  }
  *values = std::move(parsed);
  return Status::Ok();
}

/// Reads a positive integer scalar (matrix rows / cols).
bool ScalarToPositiveInt(const YAML::Node& node, int* value) {
  std::int64_t v = 0;
  if (!node.IsScalar() || !ParseInt64(node.Scalar(), &v) || v <= 0 || v > 1'000'000) return false;
  *value = static_cast<int>(v);
  return true;
}

}  // namespace

Status YamlReader::Get(const std::string& key, double* value) const {
  YAML::Node node;
  bool found = false;
  if (Status s = Lookup(*this, key, &node, &found); !s.ok() || !found) return s;
  std::string what;
  double parsed = 0.0;
  if (!ScalarToDouble(node, &parsed, &what)) return Error(key, what);
  *value = parsed;
  return Status::Ok();
}

Status YamlReader::Get(const std::string& key, int* value) const {
  YAML::Node node;
  bool found = false;
  if (Status s = Lookup(*this, key, &node, &found); !s.ok() || !found) return s;
  std::int64_t v = 0;
  if (!node.IsScalar() || !ParseInt64(node.Scalar(), &v)) {
    return Error(key, "expected an integer, got " + Describe(node));
  }
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    return Error(key, "integer " + node.Scalar() + " is out of range");
  }
  *value = static_cast<int>(v);
  return Status::Ok();
}

Status YamlReader::Get(const std::string& key, bool* value) const {
  YAML::Node node;
  bool found = false;
  if (Status s = Lookup(*this, key, &node, &found); !s.ok() || !found) return s;
  bool parsed = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, parsed)) {
    return Error(key, "expected true or false, got " + Describe(node));
  }
  *value = parsed;
  return Status::Ok();
}

Status YamlReader::Get(const std::string& key, std::string* value) const {
  YAML::Node node;
  bool found = false;
  if (Status s = Lookup(*this, key, &node, &found); !s.ok() || !found) return s;
  if (!node.IsScalar()) return Error(key, "expected a text value, got " + Describe(node));
  *value = node.Scalar();
  return Status::Ok();
}

Status YamlReader::Get(const std::string& key, std::vector<double>* value) const {
  YAML::Node node;
  bool found = false;
  if (Status s = Lookup(*this, key, &node, &found); !s.ok() || !found) return s;
  return SequenceToDoubles(*this, key, node, value);
}

Status YamlReader::Get(const std::string& key, Eigen::VectorXd* value, int expected_size) const {
  YAML::Node node;
  bool found = false;
  if (Status s = Lookup(*this, key, &node, &found); !s.ok() || !found) return s;
  std::vector<double> values;
  if (Status s = SequenceToDoubles(*this, key, node, &values); !s.ok()) return s;
  if (expected_size >= 0 && static_cast<int>(values.size()) != expected_size) {
    return Error(key, "expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(values.size()));
  }
  *value = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  return Status::Ok();
}

Status YamlReader::GetMatrix(const std::string& key, int rows, int cols, Eigen::MatrixXd* value) const {
  CHECK_GT(rows, 0);
  CHECK_GT(cols, 0);
  YAML::Node node;
  bool found = false;
  if (Status s = Lookup(*this, key, &node, &found); !s.ok() || !found) return s;
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);

  std::vector<double> data;
  if (node.IsMap()) {  // OpenCV / EuRoC: {rows: r, cols: c, data: [...]} (dt: d is allowed)
    const YamlReader matrix(node, source_, FullKey(key));
    if (Status s = matrix.CheckKnownKeys({"rows", "cols", "data", "dt"}); !s.ok()) return s;
    int file_rows = 0;
    int file_cols = 0;
    YAML::Node entry;
    bool has = false;
    for (const auto& [name, target] : {std::pair<const char*, int*>{"rows", &file_rows}, {"cols", &file_cols}}) {
      if (Status s = Lookup(matrix, name, &entry, &has); !s.ok()) return s;
      if (!has) return matrix.Error(name, "required key is missing");
      if (!ScalarToPositiveInt(entry, target)) {
        return matrix.Error(name, "expected a positive integer, got " + Describe(entry));
      }
    }
    if (file_rows != rows || file_cols != cols) {
      return Error(
          key, "expected a " + shape + " matrix, got " + std::to_string(file_rows) + "x" + std::to_string(file_cols));
    }
    if (Status s = Lookup(matrix, "data", &entry, &has); !s.ok()) return s;
    if (!has) return matrix.Error("data", "required key is missing");
    if (Status s = SequenceToDoubles(matrix, "data", entry, &data); !s.ok()) return s;
    if (static_cast<int>(data.size()) != rows * cols) {
      return matrix.Error("data", "expected " + std::to_string(rows * cols) + " numbers for " + shape + ", got " +
                                      std::to_string(data.size()));
    }
  } else if (node.IsSequence() && node.size() > 0 && node[0].IsSequence()) {  // Kalibr: list of rows
    if (static_cast<int>(node.size()) != rows) {
      return Error(key, "expected " + std::to_string(rows) + " rows, got " + std::to_string(node.size()));
    }
    for (size_t r = 0; r < node.size(); ++r) {
      std::vector<double> row;
      if (Status s = SequenceToDoubles(*this, key, node[r], &row); !s.ok()) {
        return Status::Error(s.message() + " (row " + std::to_string(r) + ")");
      }
      if (static_cast<int>(row.size()) != cols) {
        return Error(key, "row " + std::to_string(r) + ": expected " + std::to_string(cols) + " numbers, got " +
                              std::to_string(row.size()));
      }
      data.insert(data.end(), row.begin(), row.end());
    }
  } else {  // flat row-major list
    if (Status s = SequenceToDoubles(*this, key, node, &data); !s.ok()) return s;
    if (static_cast<int>(data.size()) != rows * cols) {
      return Error(key, "expected " + std::to_string(rows * cols) + " numbers for " + shape + ", got " +
                            std::to_string(data.size()));
    }
  }
  *value =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(data.data(), rows, cols);
  return Status::Ok();
}

Status YamlReader::CheckKnownKeys(const std::vector<std::string>& known) const {
  if (!node_.IsDefined() || node_.IsNull()) return Status::Ok();
  if (!node_.IsMap()) {
    return Status::Error(Where(source_, node_.Mark()) + ": " + (key_path_.empty() ? "<document>" : key_path_) +
                         ": expected a mapping, got " + Describe(node_));
  }
  for (const auto& entry : node_) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : Describe(entry.first);
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    return Status::Error(Where(source_, entry.first.Mark()) + ": " + FullKey(key) + ": unknown key (known: " + list +
                         ")");
  }
  return Status::Ok();
}

}  // namespace vio::io
