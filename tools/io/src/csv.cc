#include "vio/io/csv.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

namespace vio::io {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsBlank(text.back())) text.remove_suffix(1);
  return text;
}

}  // namespace

std::vector<std::string> SplitCsvLine(std::string_view line, char delimiter) {
  std::vector<std::string> fields;
  line = Trim(line);
  if (delimiter == ' ') {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && IsBlank(line[i])) ++i;
      size_t j = i;
      while (j < line.size() && !IsBlank(line[j])) ++j;
      if (j > i) fields.emplace_back(line.substr(i, j - i));
      i = j;
    }
    return fields;
  }
  size_t start = 0;
  while (true) {
    const size_t end = line.find(delimiter, start);
    fields.emplace_back(Trim(line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return fields;
}

StatusOr<std::vector<double>> ParseNumberList(std::string_view text, const std::string& what) {
  std::vector<double> numbers;
  if (Trim(text).empty()) return numbers;
  for (const std::string& item : SplitCsvLine(text, ',')) {
    double value = 0.0;
    if (!ParseDouble(item, &value) || !std::isfinite(value)) {
      return Status::Error(what + ": '" + item + "' is not a finite number");
    }
    numbers.push_back(value);
  }
  return numbers;
}

StatusOr<CsvFile> CsvFile::Open(const std::string& path, char delimiter) {
  auto in = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*in) return Status::Error(path + ": cannot open: " + std::strerror(errno));
  return CsvFile(path, delimiter, std::move(in));
}

bool CsvFile::Next(CsvRow* row) {
  std::string line;
  while (std::getline(*in_, line)) {
    ++line_;
    std::string_view text = Trim(line);
    // Spreadsheet exports may start with a UTF-8 byte-order mark.
    if (line_ == 1 && text.substr(0, 3) == "\xEF\xBB\xBF") text = Trim(text.substr(3));
    if (text.empty()) continue;
    if (text.front() == '#') {
      if (!header_seen_) {
        header_ = SplitCsvLine(text.substr(1), delimiter_);
        header_seen_ = true;
      }
      continue;
    }
    row->line = line_;
    row->fields = SplitCsvLine(text, delimiter_);
    row->unterminated = in_->eof();  // getline stopped at the end of the file, not at a '\n'
    return true;
  }
  return false;
}

Status CsvFile::status() const {
  if (in_->bad()) return Status::Error(path_ + ":" + std::to_string(line_) + ": read error");
  return Status::Ok();
}

bool ParseInt64(std::string_view text, std::int64_t* value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

bool ParseDouble(std::string_view text, double* value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  // YAML spells the special values .nan / .inf.
  if (text == ".nan" || text == ".NaN" || text == ".NAN") text = "nan";
  if (text == ".inf" || text == ".Inf" || text == ".INF") text = "inf";
  if (text == "-.inf" || text == "-.Inf" || text == "-.INF") text = "-inf";
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

std::string FormatDouble(double value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  CHECK(error == std::errc());
  return std::string(buffer, end);
}

std::string RowProblem(const std::string& path, int line, const std::string& field, const std::string& reason) {
  return path + ":" + std::to_string(line) + ": " + field + ": " + reason;
}

}  // namespace vio::io
