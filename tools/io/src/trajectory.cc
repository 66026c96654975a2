#include "vio/io/trajectory.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <string>

#include <glog/logging.h>

#include "vio/io/csv.h"
#include "vio/io/euroc.h"

namespace vio::io {
namespace {

constexpr int kNsDigits = 9;
/// Unit quaternions printed with ~6 decimals are off by ~1e-6; anything far off is a wrong column.
constexpr double kQuaternionNormTolerance = 1e-2;
constexpr const char* kTumFields[] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
constexpr size_t kTumColumns = 8;

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

/// A decimal number as text: value = (negative ? -1 : 1) * digits * 10^exponent.
struct DecimalText {
  bool negative = false;
  std::string digits;
  long exponent = 0;
};

/// Splits "[sign]int[.frac][e[sign]exp]" without converting to binary; nullopt if malformed.
std::optional<DecimalText> SplitDecimal(std::string_view text) {
  DecimalText decimal;
  size_t pos = 0;
  const auto sign = [&]() {
    if (pos < text.size() && (text[pos] == '+' || text[pos] == '-')) return text[pos++] == '-';
    return false;
  };
  decimal.negative = sign();
  while (pos < text.size() && IsDigit(text[pos])) decimal.digits += text[pos++];
  if (pos < text.size() && text[pos] == '.') {
    ++pos;
    while (pos < text.size() && IsDigit(text[pos])) {
      decimal.digits += text[pos++];
      --decimal.exponent;
    }
  }
  if (decimal.digits.empty()) return std::nullopt;
  if (pos < text.size() && (text[pos] == 'e' || text[pos] == 'E')) {
    ++pos;
    const bool exponent_negative = sign();
    // Far beyond any int64 nanosecond value either way; the cap keeps the arithmetic small.
    constexpr long kMaxExponent = 100000;
    long exponent = 0;
    const size_t exponent_start = pos;
    while (pos < text.size() && IsDigit(text[pos]) && exponent < kMaxExponent) {
      exponent = exponent * 10 + (text[pos++] - '0');
    }
    if (pos == exponent_start) return std::nullopt;
    decimal.exponent += exponent_negative ? -exponent : exponent;
  }
  if (pos != text.size()) return std::nullopt;
  return decimal;
}

/// |value| * 10^scale_digits rounded half away from zero, by shifting the decimal point on the
/// digits themselves; false if it does not fit in int64.
bool DecimalToInteger(DecimalText decimal, int scale_digits, std::int64_t* magnitude) {
  std::string& digits = decimal.digits;
  const long shift = decimal.exponent + scale_digits;
  bool round_up = false;
  if (shift >= 0) {
    if (digits.find_first_not_of('0') != std::string::npos) {
      // A nonzero value times 10^20 exceeds INT64_MAX (~9.2e18); no need to build the string.
      if (shift > std::numeric_limits<std::int64_t>::digits10 + 1) return false;
      digits.append(static_cast<size_t>(shift), '0');
    }
  } else {
    const size_t dropped = static_cast<size_t>(-shift);
    if (dropped >= digits.size()) {
      round_up = dropped == digits.size() && digits.front() >= '5';
      digits = "0";
    } else {
      round_up = digits[digits.size() - dropped] >= '5';
      digits.resize(digits.size() - dropped);
    }
  }
  const size_t first_nonzero = digits.find_first_not_of('0');
  digits = first_nonzero == std::string::npos ? "0" : digits.substr(first_nonzero);
  if (!ParseInt64(digits, magnitude)) return false;
  if (round_up) {
    if (*magnitude == std::numeric_limits<std::int64_t>::max()) return false;
    ++*magnitude;
  }
  return true;
}

/// One TUM row; returns "" or the problem as "file:line: field: reason".
std::string DecodeTumRow(const std::string& path, const CsvRow& row, StampedPose* pose) {
  const StatusOr<TimestampNs> t_ns = ParseSecondsToNs(row.fields[0]);
  if (!t_ns.ok()) return RowProblem(path, row.line, kTumFields[0], t_ns.status().message());
  pose->t_ns = *t_ns;
  double values[kTumColumns - 1];
  for (size_t i = 1; i < kTumColumns; ++i) {
    if (!ParseDouble(row.fields[i], &values[i - 1]) || !std::isfinite(values[i - 1])) {
      return RowProblem(path, row.line, kTumFields[i], "not a finite number: '" + row.fields[i] + "'");
    }
  }
  const Eigen::Quaterniond q(values[6], values[3], values[4], values[5]);
  if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
    return RowProblem(path, row.line, "qx qy qz qw", "quaternion norm " + FormatDouble(q.norm()) + ", expected 1");
  }
  pose->T_w_b = Pose(q, Eigen::Vector3d(values[0], values[1], values[2]));
  return "";
}

StatusOr<Trajectory> ReadTum(const std::string& path) {
  StatusOr<CsvFile> file = CsvFile::Open(path, ' ');
  if (!file.ok()) return file.status();
  Trajectory trajectory;
  CsvRow row;
  int previous_line = 0;
  bool warned_extra_columns = false;
  while (file->Next(&row)) {
    if (row.fields.size() < kTumColumns) {
      return Status::Error(RowProblem(path, row.line, kTumFields[row.fields.size()],
                                      "missing (" + std::to_string(row.fields.size()) + " of 8 TUM columns)"));
    }
    if (row.fields.size() > kTumColumns && !warned_extra_columns) {
      LOG(WARNING) << path << ":" << row.line << ": " << row.fields.size()
                   << " columns; reading the first 8 (t tx ty tz qx qy qz qw) and ignoring the rest";
      warned_extra_columns = true;
    }
    StampedPose pose;
    if (const std::string problem = DecodeTumRow(path, row, &pose); !problem.empty()) {
      return Status::Error(problem);
    }
    if (!trajectory.empty() && pose.t_ns <= trajectory.back().t_ns) {
      return Status::Error(RowProblem(path, row.line, kTumFields[0],
                                      "stamp " + FormatNsAsSeconds(pose.t_ns) + " is not after " +
                                          FormatNsAsSeconds(trajectory.back().t_ns) + " (line " +
                                          std::to_string(previous_line) + "); stamps must increase strictly"));
    }
    trajectory.push_back(pose);
    previous_line = row.line;
  }
  if (Status status = file->status(); !status.ok()) return status;
  if (trajectory.empty()) return Status::Error(path + ": no poses");
  return trajectory;
}

/// EuRoC rows go through the dataset reader, which checks columns, quaternions and stamp order.
StatusOr<Trajectory> ReadEuroc(const std::string& path) {
  StatusOr<std::vector<GroundTruthRecord>> records = ReadGroundTruthCsv(path);
  if (!records.ok()) return records.status();
  if (records->empty()) return Status::Error(path + ": no poses");
  Trajectory trajectory;
  trajectory.reserve(records->size());
  for (const GroundTruthRecord& record : *records) {
    trajectory.push_back({record.t_ns, Pose(record.q_w_b, record.p_w_b)});
  }
  return trajectory;
}

/// Writers refuse what ReadTrajectory would reject, so a written file always reads back.
Status CheckWritable(const std::string& path, const Trajectory& trajectory) {
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Pose& T = trajectory[i].T_w_b;
    if (!T.p().allFinite() || !T.q().coeffs().allFinite()) {
      return Status::Error(path + ": pose " + std::to_string(i) + ": not finite");
    }
    if (i > 0 && trajectory[i].t_ns <= trajectory[i - 1].t_ns) {
      return Status::Error(path + ": pose " + std::to_string(i) + ": timestamp " + std::to_string(trajectory[i].t_ns) +
                           " is not after " + std::to_string(trajectory[i - 1].t_ns));
    }
  }
  return Status::Ok();
}

}  // namespace

StatusOr<TimestampNs> ParseSecondsToNs(std::string_view text) {
  const std::string quoted = "'" + std::string(text) + "'";
  const std::optional<DecimalText> decimal = SplitDecimal(text);
  if (!decimal) return Status::Error("not a number: " + quoted);
  std::int64_t magnitude = 0;
  if (!DecimalToInteger(*decimal, kNsDigits, &magnitude)) {
    return Status::Error("out of range for int64 nanoseconds: " + quoted);
  }
  return decimal->negative ? -magnitude : magnitude;
}

std::string FormatNsAsSeconds(TimestampNs t_ns) {
  // Work on the unsigned magnitude so that INT64_MIN has a representable absolute value.
  const bool negative = t_ns < 0;
  const std::uint64_t magnitude = negative ? ~static_cast<std::uint64_t>(t_ns) + 1 : static_cast<std::uint64_t>(t_ns);
  constexpr std::uint64_t kNs = 1000000000ULL;
  char fraction[16];
  std::snprintf(fraction, sizeof(fraction), "%09llu", static_cast<unsigned long long>(magnitude % kNs));
  return (negative ? "-" : "") + std::to_string(magnitude / kNs) + "." + fraction;
}

StatusOr<TrajectoryFormat> DetectTrajectoryFormat(const std::string& path) {
  StatusOr<CsvFile> file = CsvFile::Open(path, ',');
  if (!file.ok()) return file.status();
  CsvRow row;
  if (!file->Next(&row)) {
    if (Status status = file->status(); !status.ok()) return status;
    return Status::Error(path + ": no poses");
  }
  return row.fields.size() > 1 ? TrajectoryFormat::kEurocCsv : TrajectoryFormat::kTum;
}

StatusOr<Trajectory> ReadTrajectory(const std::string& path) {
  const StatusOr<TrajectoryFormat> format = DetectTrajectoryFormat(path);
  if (!format.ok()) return format.status();
  return *format == TrajectoryFormat::kTum ? ReadTum(path) : ReadEuroc(path);
}

Status WriteTum(const std::string& path, const Trajectory& trajectory) {
  if (Status status = CheckWritable(path, trajectory); !status.ok()) return status;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Status::Error(path + ": cannot open for writing");
  out << "# timestamp(s) tx ty tz qx qy qz qw\n";
  for (const StampedPose& pose : trajectory) {
    const Eigen::Vector3d& p = pose.T_w_b.p();
    const Eigen::Quaterniond& q = pose.T_w_b.q();
    out << FormatNsAsSeconds(pose.t_ns);
    for (const double value : {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()}) out << ' ' << FormatDouble(value);
    out << '\n';
  }
  out.close();
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

Status WriteEurocCsv(const std::string& path, const Trajectory& trajectory,
                     const std::vector<VelocityAndBiases>& states) {
  if (!states.empty() && states.size() != trajectory.size()) {
    return Status::Error(path + ": " + std::to_string(states.size()) + " velocity/bias states for " +
                         std::to_string(trajectory.size()) + " poses");
  }
  std::vector<GroundTruthRecord> records(trajectory.size());
  for (size_t i = 0; i < trajectory.size(); ++i) {
    GroundTruthRecord& record = records[i];
    record.t_ns = trajectory[i].t_ns;
    record.p_w_b = trajectory[i].T_w_b.p();
    record.q_w_b = trajectory[i].T_w_b.q();
    if (!states.empty()) {
      record.has_velocity_and_biases = true;
      record.v_w_b = states[i].v_w_b;
      record.bg = states[i].bg;
      record.ba = states[i].ba;
    }
  }
  return WriteGroundTruthCsv(path, records);
}

}  // namespace vio::io
