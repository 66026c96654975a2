// libFuzzer harness: the camera and IMU sensor.yaml readers on arbitrary bytes. Bad YAML, wrong
// types, odd matrices and unknown models must give a Status, never a crash or an exception.

#include <cstddef>
#include <cstdint>

#include "fuzz_util.h"
#include "vio/io/euroc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The camera's name is the folder holding the file.
  const std::string path = vio::fuzz::WriteScratchFile("cam0/sensor.yaml", data, size);
  (void)vio::io::ReadCameraSensorYaml(path);
  (void)vio::io::ReadImuSensorYaml(path);
  return 0;
}
