#pragma once
// Line-oriented reading of delimited text files (EuRoC CSV, TUM trajectories) and exact,
// locale-independent number conversion. Messages follow "<file>:<line>: <field>: <reason>".

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "vio/core/status.h"

namespace vio::io {

/// One data line of a delimited file.
struct CsvRow {
  int line = 0;                     ///< 1-based line number in the file.
  std::vector<std::string> fields;  ///< Trimmed of spaces, tabs and a trailing '\r'.
  /// The file's last line and it has no line end: a writer may have stopped in the middle of it.
  bool unterminated = false;
};

/// Reads a delimited text file row by row. Lines starting with '#' are headers or comments, blank
/// lines are skipped, CRLF line ends and a leading UTF-8 byte-order mark are accepted. A delimiter
/// of ' ' splits on any run of spaces and tabs (TUM files); any other delimiter splits on each
/// occurrence (empty fields are kept).
class CsvFile {
 public:
  static StatusOr<CsvFile> Open(const std::string& path, char delimiter = ',');

  /// Next data row; false at the end of the file or after a read error (see status()).
  bool Next(CsvRow* row);
  /// Ok unless reading failed before the end of the file.
  Status status() const;

  const std::string& path() const { return path_; }
  /// Fields of the first '#' line seen (without the '#'); empty when the file has none.
  const std::vector<std::string>& header() const { return header_; }

 private:
  CsvFile(std::string path, char delimiter, std::unique_ptr<std::ifstream> in)
      : path_(std::move(path)), delimiter_(delimiter), in_(std::move(in)) {}

  std::string path_;
  char delimiter_;
  std::unique_ptr<std::ifstream> in_;
  int line_ = 0;
  std::vector<std::string> header_;
  bool header_seen_ = false;
};

/// Splits one line as CsvFile does (fields trimmed).
std::vector<std::string> SplitCsvLine(std::string_view line, char delimiter);

/// Whole-text conversions: no leading or trailing garbage, no locale. ParseDouble accepts "nan" and
/// "inf" (callers decide whether non-finite values are allowed) and a leading '+'.
bool ParseInt64(std::string_view text, std::int64_t* value);
bool ParseDouble(std::string_view text, double* value);

/// Finite numbers separated by commas, as command-line flags take them ("-100,0,50"); empty text
/// gives an empty list. Errors name `what` (e.g. "--time_shifts_ms") and the bad item.
StatusOr<std::vector<double>> ParseNumberList(std::string_view text, const std::string& what);

/// Shortest decimal text that parses back to exactly `value`.
std::string FormatDouble(double value);

/// "<file>:<line>: <field>: <reason>", the form of every row-level message.
std::string RowProblem(const std::string& path, int line, const std::string& field, const std::string& reason);

}  // namespace vio::io
