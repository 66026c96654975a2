// libFuzzer harness: the timeshift.yaml record reader on arbitrary bytes.

#include <cstddef>
#include <cstdint>

#include "fuzz_util.h"
#include "vio/io/timeshift.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vio::fuzz::WriteScratchFile(vio::io::kTimeShiftRecordFile, data, size);
  vio::StatusOr<vio::io::TimeShiftRecord> record = vio::io::ReadTimeShiftRecord(vio::fuzz::ScratchDir());
  if (record.ok()) (void)record->Find("cam0");
  return 0;
}
