#pragma once
// Time-shifted copies of EuRoC sequences, for testing online camera-IMU time-offset estimation.
//
// Adding X ms to every stamp of a camera changes that camera's true td by -X ms (vio/core/time.h:
// an image stamped t_cam was taken at IMU time t_cam + td). The copy links to the original images
// instead of duplicating them, and records the shift in <out>/timeshift.yaml.

#include <optional>
#include <string>
#include <vector>

#include "vio/core/status.h"
#include "vio/core/time.h"

namespace vio::io {

/// What one camera of a shifted copy underwent.
struct CameraTimeShift {
  std::string camera;         ///< Folder name, e.g. "cam0".
  TimestampNs shift_ns = 0;   ///< Added to every stamp of this camera (as applied, whole ns).
  double shift_ms = 0.0;      ///< shift_ns in milliseconds.
  double td_change_ms = 0.0;  ///< Change of the camera's true td: -shift_ms.
};

/// Contents of <out>/timeshift.yaml.
struct TimeShiftRecord {
  std::string source_dataset;            ///< Absolute path of the dataset that was copied.
  std::vector<CameraTimeShift> cameras;  ///< Every camera of the copy, shifted or not.

  /// The entry of `camera` ("cam1"); nullptr when the copy has no such camera.
  const CameraTimeShift* Find(const std::string& camera) const;
};

/// Name of the record file written into the output root.
constexpr const char* kTimeShiftRecordFile = "timeshift.yaml";

/// Writes a copy of the EuRoC sequence at `in_root` (folder holding mav0/, or mav0/ itself) to
/// `out_root`/mav0 with the stamps of camera folder cam<`camera`> (all cameras when nullopt) moved
/// by `shift_ms` (rounded to whole ns). Each copied cam*/data.csv names images `<new_ns>.<ext>`,
/// symbolic links to the original absolute image paths; rows whose image is missing in the source
/// stay listed without a link, like in the source. Other folders and files (imu0, ground truth,
/// sensor.yaml, body.yaml) are copied unchanged. Fails, leaving nothing behind, when the source
/// does not open strictly, when `out_root`/mav0 or the record already exists, or on write errors.
Status ShiftCameraStamps(const std::string& in_root, const std::string& out_root, double shift_ms,
                         std::optional<int> camera = std::nullopt);

/// Reads `dir`/timeshift.yaml as written by ShiftCameraStamps.
StatusOr<TimeShiftRecord> ReadTimeShiftRecord(const std::string& dir);

}  // namespace vio::io
