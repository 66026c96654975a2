// libFuzzer harness: the pipeline options loader (frontend, initializer, backend and imu sections)
// on arbitrary bytes, followed by Validate() on whatever it accepted.

#include <cstddef>
#include <cstdint>

#include "fuzz_util.h"
#include "vio/io/options_pipeline.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vio::fuzz::WriteScratchFile("options.yaml", data, size);
  vio::StatusOr<vio::PipelineOptions> options = vio::io::LoadPipelineOptions(path);
  if (options.ok()) (void)options->Validate();
  return 0;
}
