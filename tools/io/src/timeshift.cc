#include "vio/io/timeshift.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <utility>

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include "fs_util.h"
#include "vio/io/csv.h"
#include "vio/io/euroc.h"
#include "vio/io/yaml_util.h"

namespace vio::io {
namespace fs = std::filesystem;

const CameraTimeShift* TimeShiftRecord::Find(const std::string& camera) const {
  for (const CameraTimeShift& shift : cameras) {
    if (shift.camera == camera) return &shift;
  }
  return nullptr;
}

namespace {

constexpr double kNsPerMs = 1e6;

Status FsError(const fs::path& path, const std::string& what, const std::error_code& error) {
  return Status::Error(path.string() + ": " + what + ": " + error.message());
}

CameraTimeShift MakeShift(const std::string& camera, TimestampNs shift_ns) {
  CameraTimeShift shift;
  shift.camera = camera;
  shift.shift_ns = shift_ns;
  // Division by the exactly representable 1e6 keeps e.g. 12.5 ms exact.
  shift.shift_ms = static_cast<double>(shift_ns) / kNsPerMs;
  shift.td_change_ms = 0.0 - shift.shift_ms;  // 0.0 - x: no "-0" for unshifted cameras
  return shift;
}

std::string YamlScalar(const std::string& text) {
  YAML::Emitter emitter;
  emitter << YAML::DoubleQuoted << text;
  return emitter.c_str();
}

Status WriteRecord(const fs::path& path, const TimeShiftRecord& record) {
  std::string text =
      "# Written by vio_timeshift. An image stamped t_cam was taken at IMU time t_cam + td\n"
      "# (vio/core/time.h), so adding shift_ms to a camera's stamps changes its true td by\n"
      "# td_change_ms = -shift_ms.\n";
  text += "source_dataset: " + YamlScalar(record.source_dataset) + "\ncameras:\n";
  for (const CameraTimeShift& c : record.cameras) {
    text += "  - camera: " + YamlScalar(c.camera) + "\n    shift_ms: " + FormatDouble(c.shift_ms) +
            "\n    shift_ns: " + std::to_string(c.shift_ns) + "\n    td_change_ms: " + FormatDouble(c.td_change_ms) +
            "\n";
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return Status::Error(path.string() + ": cannot write the time-shift record");
  return Status::Ok();
}

/// Adds `shift_ns` to a stamp, refusing to wrap around.
bool ShiftStamp(TimestampNs t, TimestampNs shift_ns, TimestampNs* shifted) {
  if ((shift_ns > 0 && t > std::numeric_limits<TimestampNs>::max() - shift_ns) ||
      (shift_ns < 0 && t < std::numeric_limits<TimestampNs>::min() - shift_ns)) {
    return false;
  }
  *shifted = t + shift_ns;
  return true;
}

/// Copies camera folder `in_dir` to `out_dir` with stamps moved by `shift_ns`: data.csv rewritten,
/// data/ holding links named after the new stamps, every other file copied.
Status ShiftCameraFolder(const fs::path& in_dir, const fs::path& out_dir, int camera_index, TimestampNs shift_ns) {
  const std::string csv = (in_dir / "data.csv").string();
  auto images = ReadImageCsv(csv, (in_dir / "data").string(), camera_index, ReadMode::kStrict, nullptr,
                             /*check_files=*/false);
  if (!images.ok()) return images.status();

  std::error_code error;
  if (!fs::create_directories(out_dir / "data", error) && error) return FsError(out_dir / "data", "mkdir", error);
  std::vector<fs::path> entries;
  if (Status s = internal::ListDirectory(in_dir, &entries); !s.ok()) return s;
  for (const fs::path& entry : entries) {
    const std::string name = entry.filename().string();
    if (name == "data" || name == "data.csv") continue;
    fs::copy(entry, out_dir / name, fs::copy_options::recursive, error);
    if (error) return FsError(entry, "copy", error);
  }

  std::vector<ImageRecord> shifted;
  shifted.reserve(images->size());
  int missing = 0;
  for (const ImageRecord& image : *images) {
    ImageRecord out = image;
    if (!ShiftStamp(image.t_ns, shift_ns, &out.t_ns)) {
      return Status::Error(csv + ": stamp " + std::to_string(image.t_ns) + " + " + std::to_string(shift_ns) +
                           " ns does not fit in int64");
    }
    out.path = std::to_string(out.t_ns) + fs::path(image.path).extension().string();
    // The canonical target keeps links one hop deep when shifting an already shifted copy.
    const fs::path target = fs::canonical(image.path, error);
    if (error) {
      ++missing;  // listed without an image in the source: keep it so, like the source
      error.clear();
    } else {
      fs::create_symlink(target, out_dir / "data" / out.path, error);
      if (error) return FsError(out_dir / "data" / out.path, "symlink", error);
    }
    shifted.push_back(std::move(out));
  }
  if (missing > 0) {
    LOG(WARNING) << csv << ": " << missing << " listed images are missing in the source; their rows are kept";
  }
  return WriteImageCsv((out_dir / "data.csv").string(), shifted);
}

Status WriteShiftedCopy(const EurocDataset& dataset, const fs::path& out_mav0, const fs::path& record_path,
                        TimeShiftRecord* record, TimestampNs shift_ns, std::optional<int> camera) {
  std::error_code error;
  if (!fs::create_directories(out_mav0, error) && error) return FsError(out_mav0, "mkdir", error);
  const fs::path in_mav0(dataset.mav0_dir());
  for (int k = 0; k < dataset.num_cameras(); ++k) {
    const std::string& name = dataset.calibration().cameras[k].name;
    const bool shifted = !camera.has_value() || name == "cam" + std::to_string(*camera);
    const CameraTimeShift shift = MakeShift(name, shifted ? shift_ns : 0);
    if (Status s = ShiftCameraFolder(in_mav0 / name, out_mav0 / name, k, shift.shift_ns); !s.ok()) return s;
    record->cameras.push_back(shift);
  }
  std::vector<fs::path> entries;
  if (Status s = internal::ListDirectory(in_mav0, &entries); !s.ok()) return s;
  for (const fs::path& entry : entries) {
    if (record->Find(entry.filename().string()) != nullptr) continue;  // cameras are done
    fs::copy(entry, out_mav0 / entry.filename(), fs::copy_options::recursive, error);
    if (error) return FsError(entry, "copy", error);
  }
  return WriteRecord(record_path, *record);
}

}  // namespace

Status ShiftCameraStamps(const std::string& in_root, const std::string& out_root, double shift_ms,
                         std::optional<int> camera) {
  if (!std::isfinite(shift_ms) || std::abs(shift_ms) * kNsPerMs > 1e18) {
    return Status::Error("time shift of " + FormatDouble(shift_ms) + " ms is not a usable number");
  }
  auto dataset = EurocDataset::Open(in_root);
  if (!dataset.ok()) return dataset.status();
  if (camera.has_value()) {
    std::string names;
    bool found = false;
    for (const CameraCalibration& c : dataset->calibration().cameras) {
      found = found || c.name == "cam" + std::to_string(*camera);
      names += (names.empty() ? "" : ", ") + c.name;
    }
    if (!found) {
      return Status::Error(in_root + ": no camera cam" + std::to_string(*camera) +
                           " to shift (has: " + (names.empty() ? std::string("none") : names) + ")");
    }
  }

  std::error_code error;
  const fs::path out_mav0 = fs::absolute(out_root, error) / "mav0";
  if (error) return FsError(out_root, "path", error);
  const fs::path record_path = out_mav0.parent_path() / kTimeShiftRecordFile;
  for (const fs::path& existing : {out_mav0, record_path}) {
    if (fs::exists(existing, error)) {
      return Status::Error(existing.string() + ": already exists; remove it or choose another output folder");
    }
  }

  TimeShiftRecord record;
  record.source_dataset = fs::absolute(in_root, error).lexically_normal().string();
  Status status = WriteShiftedCopy(*dataset, out_mav0, record_path, &record, SecondsToNs(shift_ms * 1e-3), camera);
  if (!status.ok()) {  // leave nothing half-written behind
    fs::remove_all(out_mav0, error);
    fs::remove(record_path, error);
  }
  return status;
}

StatusOr<TimeShiftRecord> ReadTimeShiftRecord(const std::string& dir) {
  const std::string path = (fs::path(dir) / kTimeShiftRecordFile).string();
  auto node = LoadYamlFile(path);
  if (!node.ok()) return node.status();
  const YamlReader yaml(*node, path);
  if (Status s = yaml.CheckKnownKeys({"source_dataset", "cameras"}); !s.ok()) return s;
  TimeShiftRecord record;
  if (Status s = yaml.GetRequired("source_dataset", &record.source_dataset); !s.ok()) return s;
  if (!yaml.Has("cameras") || !yaml.Child("cameras").node().IsSequence()) {
    return yaml.Error("cameras", "expected a list of {camera, shift_ms, shift_ns, td_change_ms}");
  }
  const YAML::Node cameras = yaml.Child("cameras").node();
  for (size_t i = 0; i < cameras.size(); ++i) {
    const YamlReader entry(cameras[i], path, "cameras[" + std::to_string(i) + "]");
    if (Status s = entry.CheckKnownKeys({"camera", "shift_ms", "shift_ns", "td_change_ms"}); !s.ok()) return s;
    CameraTimeShift shift;
    std::string shift_ns_text;
    if (Status s = entry.GetRequired("camera", &shift.camera); !s.ok()) return s;
    if (Status s = entry.GetRequired("shift_ns", &shift_ns_text); !s.ok()) return s;
    if (!ParseInt64(shift_ns_text, &shift.shift_ns)) {
      return entry.Error("shift_ns", "expected an integer, got '" + shift_ns_text + "'");
    }
    if (Status s = entry.GetRequired("shift_ms", &shift.shift_ms); !s.ok()) return s;
    if (Status s = entry.GetRequired("td_change_ms", &shift.td_change_ms); !s.ok()) return s;
    if (shift.shift_ms != static_cast<double>(shift.shift_ns) / kNsPerMs) {
      return entry.Error("shift_ms", "does not match shift_ns");
    }
    if (shift.td_change_ms != -shift.shift_ms) return entry.Error("td_change_ms", "must be -shift_ms");
    record.cameras.push_back(std::move(shift));
  }
  return record;
}

}  // namespace vio::io
