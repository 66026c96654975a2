// vio_timeshift: writes a copy of an EuRoC sequence whose camera stamps are shifted by a known
// amount, so that online time-offset estimation can be tested against a known td change.
//
//   vio_timeshift --dataset DIR --out DIR --shift_ms X [--camera I] [--overwrite]

#include <filesystem>
#include <iostream>
#include <optional>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "vio/io/timeshift.h"

DEFINE_string(dataset, "", "EuRoC sequence to copy (folder holding mav0/, or mav0/ itself)");
DEFINE_string(out, "", "Output folder; receives mav0/ and timeshift.yaml");
DEFINE_double(shift_ms, 0.0, "Milliseconds added to the camera stamps (changes the true td by -shift_ms)");
DEFINE_int32(camera, -1, "Shift only camera folder cam<I>; -1 shifts every camera");
DEFINE_bool(overwrite, false, "Replace an existing <out>/mav0 and <out>/timeshift.yaml");

int main(int argc, char** argv) {
  gflags::SetUsageMessage("--dataset DIR --out DIR --shift_ms X [--camera I] [--overwrite]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;

  if (FLAGS_dataset.empty() || FLAGS_out.empty() || gflags::GetCommandLineFlagInfoOrDie("shift_ms").is_default) {
    std::cerr << "vio_timeshift: --dataset, --out and --shift_ms are required\n" << gflags::ProgramUsage() << "\n";
    return 2;
  }
  if (FLAGS_overwrite) {
    std::error_code error;
    std::filesystem::remove_all(std::filesystem::path(FLAGS_out) / "mav0", error);
    std::filesystem::remove(std::filesystem::path(FLAGS_out) / vio::io::kTimeShiftRecordFile, error);
  }
  const std::optional<int> camera = FLAGS_camera >= 0 ? std::optional<int>(FLAGS_camera) : std::nullopt;
  const vio::Status status = vio::io::ShiftCameraStamps(FLAGS_dataset, FLAGS_out, FLAGS_shift_ms, camera);
  if (!status.ok()) {
    std::cerr << "vio_timeshift: " << status.message() << "\n";
    return 1;
  }
  auto record = vio::io::ReadTimeShiftRecord(FLAGS_out);
  if (!record.ok()) {
    std::cerr << "vio_timeshift: " << record.status().message() << "\n";
    return 1;
  }
  for (const auto& shift : record->cameras) {
    std::cout << shift.camera << ": shift " << shift.shift_ms << " ms, true td changes by " << shift.td_change_ms
              << " ms\n";
  }
  std::cout << "wrote " << FLAGS_out << "/mav0 and " << FLAGS_out << "/" << vio::io::kTimeShiftRecordFile << "\n";
  return 0;
}
