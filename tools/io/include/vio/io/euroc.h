#pragma once
// EuRoC ASL dataset layout: <root>/mav0/{cam0,cam1,...,imu0,state_groundtruth_estimate0}.
// `root` may be the folder holding mav0/ or mav0/ itself.
//
// Reading never holds images in memory: the dataset lists image stamps and paths; images are
// decoded by the consumer when it needs them. Bad input yields a Status naming file, line and field.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/calibration.h"
#include "vio/core/imu.h"
#include "vio/core/status.h"
#include "vio/core/time.h"

namespace vio::io {

struct ImuRecord {
  TimestampNs t_ns = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< rad/s, in b
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< m/s^2, in b
};

/// The estimator's view of a record: time in seconds (IMU clock).
inline ImuSample ToImuSample(const ImuRecord& record) {
  ImuSample sample;
  sample.t = NsToSeconds(record.t_ns);
  sample.gyro = record.gyro;
  sample.accel = record.accel;
  return sample;
}

struct ImageRecord {
  int camera = 0;        ///< Index into the dataset's cameras (see EurocOpenOptions::cameras).
  TimestampNs t_ns = 0;  ///< Camera-clock stamp as written in data.csv.
  std::string path;      ///< Absolute or root-relative path to the PNG.
};

/// A row of state_groundtruth_estimate0/data.csv (EuRoC columns) or of a TUM file (pose only).
/// The pose is of the IMU body b in the ground-truth world w; q_w_b is stored normalized.
struct GroundTruthRecord {
  TimestampNs t_ns = 0;
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  bool has_velocity_and_biases = false;
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
};

/// How readers treat malformed rows. kStrict fails on the first; kLenient skips and counts them.
enum class ReadMode { kStrict, kLenient };

/// What a lenient read skipped; every entry is "file:line: field: reason". Readers add to the
/// report they are given (so one report can cover several files). Besides skipped rows, `problems`
/// also lists findings that did not drop data: IMU gaps longer than 2.5 median periods, jittered
/// image stamps, a last line without a line end.
struct ReadReport {
  int rows_read = 0;
  int rows_skipped = 0;
  std::vector<std::string> problems;
  /// Skipped rows and findings by "<folder>/<reason>", e.g. "imu0/duplicate_stamp", "cam0/image_missing",
  /// "imu0/gap" (not skipped). Reasons: wrong_column_count (e.g. a truncated line), malformed (a field
  /// that does not parse), non_finite, duplicate_stamp, stamp_not_increasing, bad_quaternion,
  /// empty_file_name, image_missing; and not skipped: gap, stamp_jitter (an image stamp interval off a
  /// whole number of median periods by more than 1 % of the period), last_line_unterminated (the
  /// file's last line has no line end, as when a writer stopped mid-line; it is read if it parses).
  std::map<std::string, int> counts;
};

/// Column layouts (header lines start with '#'; blanks around fields and CRLF are accepted):
///   imu0/data.csv:  t_ns, w_x, w_y, w_z [rad/s], a_x, a_y, a_z [m/s^2]   (7 columns)
///   cam*/data.csv:  t_ns, filename                                       (2 columns)
///   groundtruth:    t_ns, p xyz [m], q wxyz, v xyz [m/s], bg xyz [rad/s], ba xyz [m/s^2] (17), or
///                   t_ns, p xyz, q wxyz (8; has_velocity_and_biases = false)
/// Rows must have strictly increasing integer stamps and finite values; quaternions must have unit
/// norm within 1e-3. Strict mode fails on the first bad row; lenient mode skips it (see ReadReport).
StatusOr<std::vector<ImuRecord>> ReadImuCsv(const std::string& path, ReadMode mode = ReadMode::kStrict,
                                            ReadReport* report = nullptr);
/// Image list of one camera; record paths are `image_dir`/filename. `check_files` drops (and
/// reports, in either mode) rows whose PNG is missing.
StatusOr<std::vector<ImageRecord>> ReadImageCsv(const std::string& csv_path, const std::string& image_dir, int camera,
                                                ReadMode mode = ReadMode::kStrict, ReadReport* report = nullptr,
                                                bool check_files = true);
StatusOr<std::vector<GroundTruthRecord>> ReadGroundTruthCsv(const std::string& path, ReadMode mode = ReadMode::kStrict,
                                                            ReadReport* report = nullptr);

/// Camera and IMU sensor.yaml files (tolerates OpenCV's leading "%YAML:1.0" line). Camera:
/// camera_model "pinhole" with distortion_model "radial-tangential" (or "radtan") gives
/// kPinholeRadtan, "equidistant" (or "equi") gives kKannalaBrandt; T_BS becomes T_b_c; the camera
/// name is the folder holding the file; an optional `timeshift_cam_imu` (s, Kalibr's key, same sign
/// as td) gives td. Unknown keys are errors.
StatusOr<CameraCalibration> ReadCameraSensorYaml(const std::string& path);
StatusOr<ImuCalibration> ReadImuSensorYaml(const std::string& path);

struct EurocOpenOptions {
  ReadMode mode = ReadMode::kStrict;
  /// Cameras to open (cam<i> folder numbers); empty means every cam<i> folder present, in order.
  /// Dataset camera k (images(k), calibration().cameras[k], ImageRecord::camera) is the k-th listed.
  std::vector<int> cameras;
};

/// One measurement of the merged stream, in order of stamps (IMU before images on ties).
using Measurement = std::variant<ImuRecord, ImageRecord>;

class EurocDataset {
 public:
  /// Requires imu0/data.csv and cam<i>/{data.csv,sensor.yaml,data/}; ground truth
  /// (state_groundtruth_estimate0/ or gt0/) is optional. Without imu0/sensor.yaml the default
  /// ImuCalibration is used and the report says so. Missing PNGs are dropped and reported.
  /// A non-identity imu0 T_BS is folded into the cameras' T_b_c so that b is the IMU frame.
  static StatusOr<EurocDataset> Open(const std::string& root, const EurocOpenOptions& options = {});

  const std::string& mav0_dir() const { return mav0_dir_; }
  const RigCalibration& calibration() const { return calibration_; }
  int num_cameras() const { return static_cast<int>(images_.size()); }
  const std::vector<ImuRecord>& imu() const { return imu_; }
  const std::vector<ImageRecord>& images(int camera) const { return images_.at(camera); }
  /// Empty when the sequence has no state_groundtruth_estimate0/data.csv.
  const std::vector<GroundTruthRecord>& groundtruth() const { return groundtruth_; }
  /// Everything lenient reading skipped, across files.
  const ReadReport& report() const { return report_; }

  /// Merged, time-ordered stream over IMU and all cameras. It refers to the dataset, which must
  /// outlive it and stay in place (not be moved).
  class Stream {
   public:
    explicit Stream(const EurocDataset& dataset);
    std::optional<Measurement> Next();

   private:
    const EurocDataset* dataset_;
    size_t imu_index_ = 0;
    std::vector<size_t> image_index_;
  };
  Stream MakeStream() const { return Stream(*this); }

 private:
  std::string mav0_dir_;
  RigCalibration calibration_;
  std::vector<ImuRecord> imu_;
  std::vector<std::vector<ImageRecord>> images_;
  std::vector<GroundTruthRecord> groundtruth_;
  ReadReport report_;
};

/// Writers used by the simulator and the time-shift tool (EuRoC headers and column order; numbers
/// in shortest exact form, so reading back gives identical values). Records must have strictly
/// increasing stamps. WriteImageCsv writes the file name part of each path. WriteGroundTruthCsv
/// writes 17 columns when any record has velocity and biases (zeros where a record has none), else 8.
/// Sensor YAML files start with "%YAML:1.0" like EuRoC's.
Status WriteImuCsv(const std::string& path, const std::vector<ImuRecord>& imu);
Status WriteImageCsv(const std::string& path, const std::vector<ImageRecord>& images);
Status WriteGroundTruthCsv(const std::string& path, const std::vector<GroundTruthRecord>& groundtruth);
Status WriteCameraSensorYaml(const std::string& path, const CameraCalibration& camera);
Status WriteImuSensorYaml(const std::string& path, const ImuCalibration& imu);

}  // namespace vio::io
