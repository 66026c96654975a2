#include "vio/io/euroc.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <glog/logging.h>

#include "fs_util.h"
#include "vio/io/csv.h"
#include "vio/io/yaml_util.h"

namespace vio::io {
namespace fs = std::filesystem;
namespace {

/// An IMU step longer than this many median periods is reported as a gap (dropped samples).
constexpr double kImuGapFactor = 2.5;
/// A camera stamp interval farther than this fraction of the median period from every whole number
/// of periods is reported as stamp jitter: triggered cameras keep their period to microseconds
/// (EuRoC's cam0: within 0.3 us of 50 ms), so 1 % (0.5 ms at 20 Hz) is far above their own spread.
constexpr double kStampJitterFraction = 0.01;
/// Ground-truth quaternions printed with few digits are renormalized; larger errors are bad data.
constexpr double kQuaternionNormTolerance = 1e-3;
/// Max |R^T R - I| of a sensor.yaml T_BS rotation (EuRoC prints 12 digits; Kimera fewer).
constexpr double kRotationTolerance = 1e-4;
/// Problems logged one by one before only a count is logged.
constexpr int kMaxLoggedProblems = 5;

const std::vector<std::string>& ImuColumns() {
  static const std::vector<std::string> kColumns = {"timestamp [ns]",      "w_RS_S_x [rad s^-1]", "w_RS_S_y [rad s^-1]",
                                                    "w_RS_S_z [rad s^-1]", "a_RS_S_x [m s^-2]",   "a_RS_S_y [m s^-2]",
                                                    "a_RS_S_z [m s^-2]"};
  return kColumns;
}

const std::vector<std::string>& ImageColumns() {
  static const std::vector<std::string> kColumns = {"timestamp [ns]", "filename"};
  return kColumns;
}

const std::vector<std::string>& GroundTruthColumns() {
  static const std::vector<std::string> kColumns = {"timestamp",
                                                    "p_RS_R_x [m]",
                                                    "p_RS_R_y [m]",
                                                    "p_RS_R_z [m]",
                                                    "q_RS_w []",
                                                    "q_RS_x []",
                                                    "q_RS_y []",
                                                    "q_RS_z []",
                                                    "v_RS_R_x [m s^-1]",
                                                    "v_RS_R_y [m s^-1]",
                                                    "v_RS_R_z [m s^-1]",
                                                    "b_w_RS_S_x [rad s^-1]",
                                                    "b_w_RS_S_y [rad s^-1]",
                                                    "b_w_RS_S_z [rad s^-1]",
                                                    "b_a_RS_S_x [m s^-2]",
                                                    "b_a_RS_S_y [m s^-2]",
                                                    "b_a_RS_S_z [m s^-2]"};
  return kColumns;
}

constexpr size_t kGroundTruthPoseColumns = 8;
constexpr size_t kGroundTruthFullColumns = 17;

std::string JoinCounts(const std::vector<size_t>& counts) {
  std::string text;
  for (size_t i = 0; i < counts.size(); ++i) {
    if (i > 0) text += i + 1 == counts.size() ? " or " : ", ";
    text += std::to_string(counts[i]);
  }
  return text;
}

/// Parses the fields of one row; every failure becomes "file:line: <column>: <reason>".
class RowParser {
 public:
  RowParser(const std::string& path, const CsvRow& row, const std::vector<std::string>& columns)
      : path_(path), row_(row), columns_(columns) {}

  /// "file:line: column: reason"; `key` names the kind of problem for ReadReport::counts.
  std::string Problem(size_t column, const std::string& reason, const char* key = "malformed") const {
    reason_key_ = key;
    return RowProblem(path_, row_.line, Column(column), reason);
  }

  bool Stamp(size_t column, TimestampNs* t, std::string* problem) const {
    if (ParseInt64(row_.fields[column], t)) return true;
    *problem = Problem(column, "not an integer nanosecond timestamp: '" + row_.fields[column] + "'");
    return false;
  }

  bool Number(size_t column, double* value, std::string* problem) const {
    const std::string& text = row_.fields[column];
    if (!ParseDouble(text, value)) {
      *problem = Problem(column, "not a number: '" + text + "'");
      return false;
    }
    if (!std::isfinite(*value)) {
      *problem = Problem(column, "not a finite number: '" + text + "'", "non_finite");
      return false;
    }
    return true;
  }

  /// The key of the last Problem().
  const std::string& reason_key() const { return reason_key_; }

  bool Vector3(size_t first_column, Eigen::Vector3d* v, std::string* problem) const {
    for (int i = 0; i < 3; ++i) {
      if (!Number(first_column + i, &(*v)[i], problem)) return false;
    }
    return true;
  }

  std::string Column(size_t column) const {
    return column < columns_.size() ? columns_[column] : "column " + std::to_string(column + 1);
  }
  const CsvRow& row() const { return row_; }

 private:
  const std::string& path_;
  const CsvRow& row_;
  const std::vector<std::string>& columns_;
  mutable std::string reason_key_ = "malformed";
};

/// "imu0" for ".../mav0/imu0/data.csv": the folder a ReadReport count is filed under.
std::string FolderOf(const std::string& path) { return fs::path(path).parent_path().filename().string(); }

/// The file's own header names when they fit the layout (e.g. vicon2gt's "px"), else EuRoC's.
std::vector<std::string> ColumnNames(const std::vector<std::string>& header, const std::vector<std::string>& defaults,
                                     const std::vector<size_t>& column_counts) {
  const bool fits = std::find(column_counts.begin(), column_counts.end(), header.size()) != column_counts.end();
  return fits ? header : defaults;
}

/// Adds one file's outcome to the caller's report and logs skipped rows (never silent).
void MergeReport(const std::string& path, const ReadReport& local, ReadReport* report) {
  if (local.rows_skipped > 0) {
    LOG(WARNING) << path << ": skipped " << local.rows_skipped << " of " << local.rows_read + local.rows_skipped
                 << " rows; first: " << local.problems.front();
  }
  if (report == nullptr) return;
  report->rows_read += local.rows_read;
  report->rows_skipped += local.rows_skipped;
  report->problems.insert(report->problems.end(), local.problems.begin(), local.problems.end());
  for (const auto& [key, count] : local.counts) report->counts[key] += count;
}

/// Reports (does not skip) a last line without a line end. A good file may end so too, but a
/// recorder stopped mid-write leaves one, and a line cut inside its last number still parses.
void ReportUnterminatedLine(const std::string& path, const CsvRow& row, ReadReport* local) {
  const std::string problem =
      RowProblem(path, row.line, "line end", "the last line has no line end: it may have been cut short");
  LOG(WARNING) << problem;
  local->problems.push_back(problem);
  ++local->counts[FolderOf(path) + "/last_line_unterminated"];
}

/// Rows of one file decoded by `decode(parser, &record) -> problem ("" when fine)`, with stamps
/// checked to increase strictly. `lines` receives the line of each accepted record.
template <typename Record, typename Decode>
StatusOr<std::vector<Record>> ReadRows(const std::string& path, ReadMode mode, ReadReport* local,
                                       const std::vector<std::string>& default_columns,
                                       const std::vector<size_t>& column_counts, Decode decode,
                                       std::vector<int>* lines) {
  auto file = CsvFile::Open(path);
  if (!file.ok()) return file.status();
  std::vector<Record> records;
  std::vector<std::string> columns;
  CsvRow row;
  TimestampNs last_t = 0;
  int last_line = 0;
  while (file->Next(&row)) {
    if (columns.empty()) columns = ColumnNames(file->header(), default_columns, column_counts);
    if (row.unterminated) ReportUnterminatedLine(path, row, local);
    const RowParser parser(path, row, columns);
    Record record;
    std::string problem;
    std::string key;
    if (std::find(column_counts.begin(), column_counts.end(), row.fields.size()) == column_counts.end()) {
      problem =
          RowProblem(path, row.line, "columns",
                     "expected " + JoinCounts(column_counts) + " columns, got " + std::to_string(row.fields.size()));
      key = "wrong_column_count";
    } else {
      problem = decode(parser, &record);
      key = parser.reason_key();
    }
    if (problem.empty() && last_line > 0 && record.t_ns <= last_t) {
      const bool duplicate = record.t_ns == last_t;
      problem = parser.Problem(0,
                               duplicate ? "duplicate timestamp " + std::to_string(record.t_ns) + " (also at line " +
                                               std::to_string(last_line) + ")"
                                         : "timestamp " + std::to_string(record.t_ns) + " is not after " +
                                               std::to_string(last_t) + " (line " + std::to_string(last_line) +
                                               "); stamps must increase strictly",
                               duplicate ? "duplicate_stamp" : "stamp_not_increasing");
      key = parser.reason_key();
    }
    if (!problem.empty()) {
      if (mode == ReadMode::kStrict) return Status::Error(problem);
      local->problems.push_back(std::move(problem));
      ++local->counts[FolderOf(path) + "/" + key];
      ++local->rows_skipped;
      continue;
    }
    last_t = record.t_ns;
    last_line = row.line;
    records.push_back(std::move(record));
    if (lines != nullptr) lines->push_back(row.line);
    ++local->rows_read;
  }
  if (Status s = file->status(); !s.ok()) return s;
  return records;
}

/// Reports (does not fail on) stamp intervals of `records` that `describe(step_ms, median_ms)`
/// finds wrong (a non-empty reason), counted under "<folder>/<key>", the first few logged.
template <typename Record, typename Describe>
void ReportStampSteps(const std::string& path, const std::vector<Record>& records, const std::vector<int>& lines,
                      const std::string& key, Describe describe, ReadReport* local) {
  if (records.size() < 3) return;
  std::vector<TimestampNs> steps(records.size() - 1);
  for (size_t i = 1; i < records.size(); ++i) steps[i - 1] = records[i].t_ns - records[i - 1].t_ns;
  std::vector<TimestampNs> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median_ms = static_cast<double>(sorted[sorted.size() / 2]) * 1e-6;
  int found = 0;
  for (size_t i = 0; i < steps.size(); ++i) {
    const std::string reason = describe(static_cast<double>(steps[i]) * 1e-6, median_ms);
    if (reason.empty()) continue;
    // Column 0 is "timestamp [ns]" in every EuRoC file.
    const std::string problem = RowProblem(path, lines[i + 1], ImageColumns()[0], reason);
    if (found < kMaxLoggedProblems) LOG(WARNING) << problem;
    local->problems.push_back(problem);
    ++local->counts[FolderOf(path) + "/" + key];
    ++found;
  }
  if (found > kMaxLoggedProblems) LOG(WARNING) << path << ": " << found << " rows with " << key << " in total";
}

/// IMU steps longer than kImuGapFactor median periods.
std::string DescribeImuGap(double step_ms, double median_ms) {
  if (step_ms <= kImuGapFactor * median_ms) return "";
  std::ostringstream reason;
  reason << "IMU gap of " << step_ms << " ms before this sample (" << step_ms / median_ms
         << " times the median period of " << median_ms << " ms)";
  return reason.str();
}

/// Image stamp intervals off a whole number of median periods by more than kStampJitterFraction of
/// it (a dropped frame is a whole number of periods: counted elsewhere, not here).
std::string DescribeStampJitter(double step_ms, double median_ms) {
  const double periods = std::max(1.0, std::round(step_ms / median_ms));
  const double off_ms = step_ms - periods * median_ms;
  if (std::abs(off_ms) <= kStampJitterFraction * median_ms) return "";
  std::ostringstream reason;
  reason << "stamp interval of " << step_ms << " ms before this image is " << off_ms << " ms off " << periods
         << " median period(s) of " << median_ms << " ms";
  return reason.str();
}

}  // namespace

StatusOr<std::vector<ImuRecord>> ReadImuCsv(const std::string& path, ReadMode mode, ReadReport* report) {
  const auto decode = [](const RowParser& p, ImuRecord* r) {
    std::string problem;
    if (p.Stamp(0, &r->t_ns, &problem) && p.Vector3(1, &r->gyro, &problem)) p.Vector3(4, &r->accel, &problem);
    return problem;
  };
  ReadReport local;
  std::vector<int> lines;
  auto imu = ReadRows<ImuRecord>(path, mode, &local, ImuColumns(), {ImuColumns().size()}, decode, &lines);
  if (!imu.ok()) return imu.status();
  ReportStampSteps(path, *imu, lines, "gap", DescribeImuGap, &local);
  MergeReport(path, local, report);
  return imu;
}

StatusOr<std::vector<ImageRecord>> ReadImageCsv(const std::string& csv_path, const std::string& image_dir, int camera,
                                                ReadMode mode, ReadReport* report, bool check_files) {
  const auto decode = [&](const RowParser& p, ImageRecord* r) {
    std::string problem;
    if (!p.Stamp(0, &r->t_ns, &problem)) return problem;
    const std::string& name = p.row().fields[1];
    if (name.empty()) return p.Problem(1, "empty file name", "empty_file_name");
    r->camera = camera;
    r->path = fs::path(name).is_absolute() ? name : image_dir + "/" + name;
    return problem;
  };
  ReadReport local;
  std::vector<int> lines;
  auto images = ReadRows<ImageRecord>(csv_path, mode, &local, ImageColumns(), {ImageColumns().size()}, decode, &lines);
  if (!images.ok()) return images.status();
  ReportStampSteps(csv_path, *images, lines, "stamp_jitter", DescribeStampJitter, &local);
  if (check_files) {
    std::vector<ImageRecord> present;
    present.reserve(images->size());
    for (size_t i = 0; i < images->size(); ++i) {
      std::error_code error;
      if (fs::is_regular_file((*images)[i].path, error)) {
        present.push_back(std::move((*images)[i]));
        continue;
      }
      local.problems.push_back(
          RowProblem(csv_path, lines[i], ImageColumns()[1], "image file missing: " + (*images)[i].path));
      ++local.counts[FolderOf(csv_path) + "/image_missing"];
      --local.rows_read;
      ++local.rows_skipped;
    }
    *images = std::move(present);
  }
  MergeReport(csv_path, local, report);
  return images;
}

StatusOr<std::vector<GroundTruthRecord>> ReadGroundTruthCsv(const std::string& path, ReadMode mode,
                                                            ReadReport* report) {
  const auto decode = [](const RowParser& p, GroundTruthRecord* r) {
    std::string problem;
    Eigen::Vector4d wxyz;
    if (!p.Stamp(0, &r->t_ns, &problem) || !p.Vector3(1, &r->p_w_b, &problem)) return problem;
    for (int i = 0; i < 4; ++i) {
      if (!p.Number(4 + i, &wxyz[i], &problem)) return problem;
    }
    const double norm = wxyz.norm();
    if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
      std::ostringstream reason;
      reason << "quaternion (w, x, y, z) has norm " << norm << ", expected 1";
      return p.Problem(4, reason.str(), "bad_quaternion");
    }
    r->q_w_b = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized();
    r->has_velocity_and_biases = p.row().fields.size() == kGroundTruthFullColumns;
    if (r->has_velocity_and_biases && p.Vector3(8, &r->v_w_b, &problem) && p.Vector3(11, &r->bg, &problem)) {
      p.Vector3(14, &r->ba, &problem);
    }
    return problem;
  };
  ReadReport local;
  auto groundtruth = ReadRows<GroundTruthRecord>(path, mode, &local, GroundTruthColumns(),
                                                 {kGroundTruthFullColumns, kGroundTruthPoseColumns}, decode, nullptr);
  if (!groundtruth.ok()) return groundtruth.status();
  MergeReport(path, local, report);
  return groundtruth;
}

// ---------------------------------------------------------------------------------------------
// sensor.yaml

namespace {

/// EuRoC T_BS (sensor S in body B) as a Pose, checked to be a rigid transform.
Status ReadSensorInBody(const YamlReader& yaml, bool required, Pose* T_BS) {
  if (!yaml.Has("T_BS")) return required ? yaml.Error("T_BS", "required key is missing") : Status::Ok();
  Eigen::MatrixXd T;
  if (Status s = yaml.GetMatrix("T_BS", 4, 4, &T); !s.ok()) return s;
  if (T.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
    return yaml.Error("T_BS", "last row must be [0, 0, 0, 1]");
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orthonormality_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormality_error > kRotationTolerance || R.determinant() < 0.0) {
    std::ostringstream what;
    what << "rotation part is not a rotation (max |R^T R - I| = " << orthonormality_error
         << ", det = " << R.determinant() << ")";
    return yaml.Error("T_BS", what.str());
  }
  *T_BS = Pose::FromMatrix(T);
  return Status::Ok();
}

Status CheckSensorType(const YamlReader& yaml, const std::string& expected) {
  std::string type = expected;
  if (Status s = yaml.Get("sensor_type", &type); !s.ok()) return s;
  if (type != expected) return yaml.Error("sensor_type", "expected '" + expected + "', got '" + type + "'");
  return Status::Ok();
}

Status GetPositive(const YamlReader& yaml, const std::string& key, bool required, double* value) {
  if (Status s = required ? yaml.GetRequired(key, value) : yaml.Get(key, value); !s.ok()) return s;
  if (*value <= 0.0) return yaml.Error(key, "must be > 0, got " + FormatDouble(*value));
  return Status::Ok();
}

StatusOr<YamlReader> LoadSensorYaml(const std::string& path, const std::vector<std::string>& known_keys) {
  auto node = LoadYamlFile(path);
  if (!node.ok()) return node.status();
  YamlReader yaml(*node, path);
  if (!node->IsMap()) return Status::Error(path + ": expected a YAML mapping of sensor fields");
  if (Status s = yaml.CheckKnownKeys(known_keys); !s.ok()) return s;
  return yaml;
}

/// The IMU calibration and the IMU's pose in the EuRoC body frame (identity for EuRoC itself).
Status ReadImuSensorYamlWithPose(const std::string& path, ImuCalibration* imu, Pose* T_BS) {
  auto yaml =
      LoadSensorYaml(path, {"sensor_type", "comment", "T_BS", "rate_hz", "gyroscope_noise_density",
                            "gyroscope_random_walk", "accelerometer_noise_density", "accelerometer_random_walk"});
  if (!yaml.ok()) return yaml.status();
  if (Status s = CheckSensorType(*yaml, "imu"); !s.ok()) return s;
  if (Status s = ReadSensorInBody(*yaml, /*required=*/false, T_BS); !s.ok()) return s;
  ImuNoise& noise = imu->noise;
  const std::pair<const char*, double*> densities[] = {{"gyroscope_noise_density", &noise.gyro_noise_density},
                                                       {"gyroscope_random_walk", &noise.gyro_random_walk},
                                                       {"accelerometer_noise_density", &noise.accel_noise_density},
                                                       {"accelerometer_random_walk", &noise.accel_random_walk}};
  for (const auto& [key, value] : densities) {
    if (Status s = GetPositive(*yaml, key, /*required=*/true, value); !s.ok()) return s;
  }
  return GetPositive(*yaml, "rate_hz", /*required=*/false, &imu->rate_hz);
}

StatusOr<CameraModelType> ModelFromEuroc(const YamlReader& yaml) {
  std::string camera_model;
  std::string distortion_model;
  if (Status s = yaml.GetRequired("camera_model", &camera_model); !s.ok()) return s;
  if (Status s = yaml.GetRequired("distortion_model", &distortion_model); !s.ok()) return s;
  if (camera_model != "pinhole") {
    return yaml.Error("camera_model", "unsupported camera model '" + camera_model + "' (supported: pinhole)");
  }
  if (distortion_model == "radial-tangential" || distortion_model == "radtan") return CameraModelType::kPinholeRadtan;
  if (distortion_model == "equidistant" || distortion_model == "equi") return CameraModelType::kKannalaBrandt;
  return yaml.Error("distortion_model", "unsupported distortion model '" + distortion_model +
                                            "' (supported: radial-tangential, equidistant)");
}

}  // namespace

StatusOr<CameraCalibration> ReadCameraSensorYaml(const std::string& path) {
  auto yaml = LoadSensorYaml(path, {"sensor_type", "comment", "T_BS", "rate_hz", "resolution", "camera_model",
                                    "intrinsics", "distortion_model", "distortion_coefficients", "timeshift_cam_imu"});
  if (!yaml.ok()) return yaml.status();
  CameraCalibration camera;
  std::error_code error;
  camera.name = fs::absolute(path, error).lexically_normal().parent_path().filename().string();
  if (Status s = CheckSensorType(*yaml, "camera"); !s.ok()) return s;
  if (Status s = ReadSensorInBody(*yaml, /*required=*/true, &camera.T_b_c); !s.ok()) return s;
  if (Status s = GetPositive(*yaml, "rate_hz", /*required=*/false, &camera.rate_hz); !s.ok()) return s;

  Eigen::VectorXd resolution;
  if (Status s = yaml->GetRequired("resolution", &resolution); !s.ok()) return s;
  if (resolution.size() != 2 || (resolution.array() < 1.0).any() ||
      (resolution.array() != resolution.array().round()).any() || (resolution.array() > 1e6).any()) {
    return yaml->Error("resolution", "expected [width, height] as two positive integers");
  }
  camera.width = static_cast<int>(resolution[0]);
  camera.height = static_cast<int>(resolution[1]);

  auto model = ModelFromEuroc(*yaml);
  if (!model.ok()) return model.status();
  camera.model = *model;
  Eigen::VectorXd intrinsics;
  Eigen::VectorXd distortion;
  if (Status s = yaml->GetRequired("intrinsics", &intrinsics); !s.ok()) return s;
  if (intrinsics.size() != 4)
    return yaml->Error("intrinsics",
                       "expected [fu, fv, cu, cv], got " + std::to_string(intrinsics.size()) + " numbers");
  if (intrinsics[0] <= 0.0 || intrinsics[1] <= 0.0) return yaml->Error("intrinsics", "focal lengths must be > 0");
  if (Status s = yaml->GetRequired("distortion_coefficients", &distortion); !s.ok()) return s;
  if (distortion.size() != 4) {
    return yaml->Error("distortion_coefficients", "expected 4 coefficients, got " + std::to_string(distortion.size()));
  }
  camera.params.resize(8);
  camera.params << intrinsics, distortion;
  if (Status s = yaml->Get("timeshift_cam_imu", &camera.td); !s.ok()) return s;
  return camera;
}

StatusOr<ImuCalibration> ReadImuSensorYaml(const std::string& path) {
  ImuCalibration imu;
  Pose T_BS;
  if (Status s = ReadImuSensorYamlWithPose(path, &imu, &T_BS); !s.ok()) return s;
  return imu;
}

// ---------------------------------------------------------------------------------------------
// Dataset

namespace {

bool IsDirectory(const fs::path& path) {
  std::error_code error;
  return fs::is_directory(path, error);
}

bool IsFile(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error);
}

StatusOr<std::string> FindMav0(const std::string& root) {
  std::error_code error;
  const fs::path absolute = fs::absolute(root, error);
  if (error) return Status::Error(root + ": " + error.message());
  if (IsDirectory(absolute / "mav0")) return (absolute / "mav0").lexically_normal().string();
  if (IsDirectory(absolute / "imu0")) return absolute.lexically_normal().string();
  if (!IsDirectory(absolute)) return Status::Error(root + ": no such dataset folder");
  return Status::Error(root + ": not an EuRoC dataset (no mav0/ folder and no imu0/ folder)");
}

constexpr size_t kMaxCameraDigits = 4;

/// Numbers of the cam<i> folders, ascending.
StatusOr<std::vector<int>> FindCameraFolders(const std::string& mav0_dir) {
  std::vector<fs::path> entries;
  if (Status s = internal::ListDirectory(mav0_dir, &entries); !s.ok()) return s;
  std::vector<int> cameras;
  for (const fs::path& entry : entries) {
    const std::string name = entry.filename().string();
    const std::string digits = name.rfind("cam", 0) == 0 ? name.substr(3) : "";
    const bool numbered = !digits.empty() && digits.size() <= kMaxCameraDigits &&
                          std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (numbered && IsDirectory(entry)) cameras.push_back(std::stoi(digits));
  }
  std::sort(cameras.begin(), cameras.end());
  return cameras;
}

Status RequireFile(const fs::path& path, const std::string& what) {
  if (IsFile(path)) return Status::Ok();
  return Status::Error(path.string() + ": missing " + what);
}

}  // namespace

StatusOr<EurocDataset> EurocDataset::Open(const std::string& root, const EurocOpenOptions& options) {
  auto mav0 = FindMav0(root);
  if (!mav0.ok()) return mav0.status();
  EurocDataset dataset;
  dataset.mav0_dir_ = *mav0;
  const fs::path dir(dataset.mav0_dir_);

  const fs::path imu_dir = dir / "imu0";
  if (Status s = RequireFile(imu_dir / "data.csv", "IMU file (imu0/ is required)"); !s.ok()) return s;
  Pose T_body_imu;
  const fs::path imu_yaml = imu_dir / "sensor.yaml";
  if (IsFile(imu_yaml)) {
    if (Status s = ReadImuSensorYamlWithPose(imu_yaml.string(), &dataset.calibration_.imu, &T_body_imu); !s.ok()) {
      return s;
    }
  } else {  // Some ASL-layout exports (Kimera's) omit it; the EuRoC defaults are then a guess.
    const std::string problem = imu_yaml.string() + ": missing; using the default IMU noise and rate";
    LOG(WARNING) << problem;
    dataset.report_.problems.push_back(problem);
  }
  auto imu = ReadImuCsv((imu_dir / "data.csv").string(), options.mode, &dataset.report_);
  if (!imu.ok()) return imu.status();
  dataset.imu_ = std::move(*imu);
  if (dataset.imu_.empty()) return Status::Error((imu_dir / "data.csv").string() + ": no IMU samples");

  std::vector<int> cameras = options.cameras;
  if (cameras.empty()) {
    auto found = FindCameraFolders(dataset.mav0_dir_);
    if (!found.ok()) return found.status();
    cameras = std::move(*found);
  }
  // EuRoC's T_BS are relative to a body frame; ours is the IMU, so fold in the IMU's own T_BS.
  const bool imu_is_body = T_body_imu.q().vec().isZero(0.0) && T_body_imu.p().isZero(0.0);
  const Pose T_imu_body = T_body_imu.Inverse();
  for (size_t k = 0; k < cameras.size(); ++k) {
    const fs::path cam_dir = dir / ("cam" + std::to_string(cameras[k]));
    if (!IsDirectory(cam_dir)) return Status::Error(cam_dir.string() + ": camera folder not found");
    for (const char* file : {"data.csv", "sensor.yaml"}) {
      if (Status s = RequireFile(cam_dir / file, "camera file"); !s.ok()) return s;
    }
    auto camera = ReadCameraSensorYaml((cam_dir / "sensor.yaml").string());
    if (!camera.ok()) return camera.status();
    if (!imu_is_body) camera->T_b_c = T_imu_body * camera->T_b_c;
    auto images = ReadImageCsv((cam_dir / "data.csv").string(), (cam_dir / "data").string(), static_cast<int>(k),
                               options.mode, &dataset.report_, /*check_files=*/true);
    if (!images.ok()) return images.status();
    dataset.calibration_.cameras.push_back(std::move(*camera));
    dataset.images_.push_back(std::move(*images));
  }

  for (const char* folder : {"state_groundtruth_estimate0", "gt0"}) {
    const fs::path csv = dir / folder / "data.csv";
    if (!IsFile(csv)) continue;
    auto groundtruth = ReadGroundTruthCsv(csv.string(), options.mode, &dataset.report_);
    if (!groundtruth.ok()) return groundtruth.status();
    dataset.groundtruth_ = std::move(*groundtruth);
    break;
  }
  return dataset;
}

EurocDataset::Stream::Stream(const EurocDataset& dataset)
    : dataset_(&dataset), image_index_(dataset.images_.size(), 0) {}

std::optional<Measurement> EurocDataset::Stream::Next() {
  const auto& all_images = dataset_->images_;
  // The earliest pending image; ties go to the lower camera index.
  const ImageRecord* image = nullptr;
  size_t camera = 0;
  for (size_t c = 0; c < image_index_.size(); ++c) {
    if (image_index_[c] >= all_images[c].size()) continue;
    const ImageRecord& candidate = all_images[c][image_index_[c]];
    if (image == nullptr || candidate.t_ns < image->t_ns) {
      image = &candidate;
      camera = c;
    }
  }
  const bool imu_left = imu_index_ < dataset_->imu_.size();
  // IMU first on ties: the sample at an image's stamp is needed to propagate up to that image.
  if (imu_left && (image == nullptr || dataset_->imu_[imu_index_].t_ns <= image->t_ns)) {
    return Measurement(dataset_->imu_[imu_index_++]);
  }
  if (image == nullptr) return std::nullopt;
  ++image_index_[camera];
  return Measurement(*image);
}

// ---------------------------------------------------------------------------------------------
// Writers

namespace {

Status WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Status::Error(path + ": cannot open for writing: " + std::strerror(errno));
  out << text;
  out.close();
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

/// Writers refuse what the readers would reject, so a written file always reads back.
template <typename Record>
Status CheckIncreasing(const std::string& path, const std::vector<Record>& records) {
  for (size_t i = 1; i < records.size(); ++i) {
    if (records[i].t_ns <= records[i - 1].t_ns) {
      return Status::Error(path + ": record " + std::to_string(i) + ": timestamp " + std::to_string(records[i].t_ns) +
                           " is not after " + std::to_string(records[i - 1].t_ns));
    }
  }
  return Status::Ok();
}

template <typename Vector>
Status CheckFinite(const std::string& path, size_t index, const char* what, const Vector& v) {
  if (v.allFinite()) return Status::Ok();
  return Status::Error(path + ": record " + std::to_string(index) + ": " + what + " is not finite");
}

void AppendCsv(const Eigen::Vector3d& v, std::string* line) {
  for (int i = 0; i < 3; ++i) *line += "," + FormatDouble(v[i]);
}

std::string Join(const std::vector<std::string>& items, const std::string& separator) {
  std::string text;
  for (size_t i = 0; i < items.size(); ++i) text += (i > 0 ? separator : "") + items[i];
  return text;
}

std::string YamlList(const Eigen::VectorXd& v) {
  std::vector<std::string> items;
  for (Eigen::Index i = 0; i < v.size(); ++i) items.push_back(FormatDouble(v[i]));
  return "[" + Join(items, ", ") + "]";
}

/// EuRoC's T_BS block: a 4x4 {cols, rows, data} mapping, one matrix row per line.
std::string SensorInBodyYaml(const Pose& pose) {
  const Eigen::Matrix4d T = pose.Matrix();
  std::string text = "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int r = 0; r < 4; ++r) {
    std::vector<std::string> items;
    items.reserve(4);
    for (int c = 0; c < 4; ++c) items.push_back(FormatDouble(T(r, c)));
    text += (r > 0 ? ",\n         " : "") + Join(items, ", ");
  }
  return text + "]\n";
}

std::string YamlScalar(const std::string& text) {
  YAML::Emitter emitter;
  emitter << text;
  return emitter.c_str();
}

}  // namespace

Status WriteImuCsv(const std::string& path, const std::vector<ImuRecord>& imu) {
  if (Status s = CheckIncreasing(path, imu); !s.ok()) return s;
  std::string text = "#" + Join(ImuColumns(), ",") + "\n";
  for (size_t i = 0; i < imu.size(); ++i) {
    if (Status s = CheckFinite(path, i, "gyro", imu[i].gyro); !s.ok()) return s;
    if (Status s = CheckFinite(path, i, "accel", imu[i].accel); !s.ok()) return s;
    std::string line = std::to_string(imu[i].t_ns);
    AppendCsv(imu[i].gyro, &line);
    AppendCsv(imu[i].accel, &line);
    text += line + "\n";
  }
  return WriteTextFile(path, text);
}

Status WriteImageCsv(const std::string& path, const std::vector<ImageRecord>& images) {
  if (Status s = CheckIncreasing(path, images); !s.ok()) return s;
  std::string text = "#timestamp [ns],filename\n";
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string name = fs::path(images[i].path).filename().string();
    if (name.empty() || name.find_first_of(",\n\r#") != std::string::npos || name.front() == ' ' ||
        name.back() == ' ') {
      return Status::Error(path + ": record " + std::to_string(i) + ": file name '" + name +
                           "' cannot be written to a CSV row");
    }
    text += std::to_string(images[i].t_ns) + "," + name + "\n";
  }
  return WriteTextFile(path, text);
}

Status WriteGroundTruthCsv(const std::string& path, const std::vector<GroundTruthRecord>& groundtruth) {
  if (Status s = CheckIncreasing(path, groundtruth); !s.ok()) return s;
  const bool full = std::any_of(groundtruth.begin(), groundtruth.end(),
                                [](const GroundTruthRecord& r) { return r.has_velocity_and_biases; });
  const size_t columns = full ? kGroundTruthFullColumns : kGroundTruthPoseColumns;
  const std::vector<std::string> names(GroundTruthColumns().begin(), GroundTruthColumns().begin() + columns);
  std::string text = "#" + Join(names, ", ") + "\n";
  for (size_t i = 0; i < groundtruth.size(); ++i) {
    const GroundTruthRecord& r = groundtruth[i];
    if (Status s = CheckFinite(path, i, "p_w_b", r.p_w_b); !s.ok()) return s;
    if (Status s = CheckFinite(path, i, "q_w_b", r.q_w_b.coeffs()); !s.ok()) return s;
    const Eigen::Quaterniond q = r.q_w_b.normalized();
    std::string line = std::to_string(r.t_ns);
    AppendCsv(r.p_w_b, &line);
    line +=
        "," + FormatDouble(q.w()) + "," + FormatDouble(q.x()) + "," + FormatDouble(q.y()) + "," + FormatDouble(q.z());
    if (full) {
      const bool has = r.has_velocity_and_biases;
      for (const auto* v : {&r.v_w_b, &r.bg, &r.ba}) {
        if (Status s = CheckFinite(path, i, "velocity / bias", *v); !s.ok()) return s;
        AppendCsv(has ? *v : Eigen::Vector3d::Zero(), &line);
      }
    }
    text += line + "\n";
  }
  return WriteTextFile(path, text);
}

Status WriteCameraSensorYaml(const std::string& path, const CameraCalibration& camera) {
  if (camera.params.size() != 8 || !camera.params.allFinite()) {
    return Status::Error(path + ": camera '" + camera.name +
                         "' needs 8 finite parameters (fx fy cx cy + 4 distortion), got " +
                         std::to_string(camera.params.size()));
  }
  if (camera.width <= 0 || camera.height <= 0 || !(camera.rate_hz > 0.0) || !std::isfinite(camera.td)) {
    return Status::Error(path + ": camera '" + camera.name + "': width, height and rate_hz must be > 0, td finite");
  }
  const bool radtan = camera.model == CameraModelType::kPinholeRadtan;
  std::string text =
      "%YAML:1.0\n# General sensor definitions.\nsensor_type: camera\ncomment: " + YamlScalar(camera.name) +
      "\n\n# Sensor extrinsics wrt. the body-frame.\n" + SensorInBodyYaml(camera.T_b_c);
  text += "\n# Camera specific definitions.\nrate_hz: " + FormatDouble(camera.rate_hz) + "\n";
  text += "resolution: [" + std::to_string(camera.width) + ", " + std::to_string(camera.height) + "]\n";
  text += "camera_model: pinhole\nintrinsics: " + YamlList(camera.params.head<4>()) + " #fu, fv, cu, cv\n";
  text += std::string("distortion_model: ") + (radtan ? "radial-tangential" : "equidistant") + "\n";
  text += "distortion_coefficients: " + YamlList(camera.params.tail<4>()) + "\n";
  if (camera.td != 0.0) {
    text += "# [s] image stamped t_cam was taken at IMU time t_cam + timeshift_cam_imu\ntimeshift_cam_imu: " +
            FormatDouble(camera.td) + "\n";
  }
  return WriteTextFile(path, text);
}

Status WriteImuSensorYaml(const std::string& path, const ImuCalibration& imu) {
  const ImuNoise& n = imu.noise;
  for (double value :
       {n.gyro_noise_density, n.gyro_random_walk, n.accel_noise_density, n.accel_random_walk, imu.rate_hz}) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return Status::Error(path + ": IMU noise densities and rate_hz must be finite and > 0");
    }
  }
  std::string text =
      "%YAML:1.0\n# General sensor definitions.\nsensor_type: imu\ncomment: IMU\n\n"
      "# Sensor extrinsics wrt. the body-frame.\n" +
      SensorInBodyYaml(Pose());
  text += "rate_hz: " + FormatDouble(imu.rate_hz) + "\n\n# inertial sensor noise model parameters (static)\n";
  text += "gyroscope_noise_density: " + FormatDouble(n.gyro_noise_density) + "     # [ rad / s / sqrt(Hz) ]\n";
  text += "gyroscope_random_walk: " + FormatDouble(n.gyro_random_walk) + "       # [ rad / s^2 / sqrt(Hz) ]\n";
  text += "accelerometer_noise_density: " + FormatDouble(n.accel_noise_density) + "  # [ m / s^2 / sqrt(Hz) ]\n";
  text += "accelerometer_random_walk: " + FormatDouble(n.accel_random_walk) + "    # [ m / s^3 / sqrt(Hz) ]\n";
  return WriteTextFile(path, text);
}

}  // namespace vio::io
