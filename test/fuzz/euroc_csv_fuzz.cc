// libFuzzer harness: the EuRoC CSV readers (imu0, cam*/data.csv, ground truth) on arbitrary bytes,
// in strict and lenient mode. A reader must return a Status, never crash, and a lenient read must
// account for every row it skipped.

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_util.h"
#include "vio/io/euroc.h"

namespace {

void CheckReport(const vio::io::ReadReport& report) {
  if (report.rows_skipped < 0 || report.rows_read < 0) std::abort();
  if (static_cast<size_t>(report.rows_skipped) > report.problems.size()) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using vio::io::ReadMode;
  const std::string path = vio::fuzz::WriteScratchFile("data.csv", data, size);
  for (ReadMode mode : {ReadMode::kStrict, ReadMode::kLenient}) {
    vio::io::ReadReport imu_report;
    (void)vio::io::ReadImuCsv(path, mode, &imu_report);
    CheckReport(imu_report);
    vio::io::ReadReport image_report;
    (void)vio::io::ReadImageCsv(path, vio::fuzz::ScratchDir(), /*camera=*/0, mode, &image_report,
                                /*check_files=*/false);
    CheckReport(image_report);
    vio::io::ReadReport gt_report;
    (void)vio::io::ReadGroundTruthCsv(path, mode, &gt_report);
    CheckReport(gt_report);
  }
  return 0;
}
