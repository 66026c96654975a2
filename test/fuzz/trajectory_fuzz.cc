// libFuzzer harness: the TUM / EuRoC CSV trajectory reader (format auto-detected) and the exact
// seconds-to-nanoseconds parser, on arbitrary bytes. Whatever reads must write back and read again
// to the same stamps.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "fuzz_util.h"
#include "vio/io/trajectory.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vio::fuzz::WriteScratchFile("trajectory.txt", data, size);
  (void)vio::io::DetectTrajectoryFormat(path);
  vio::StatusOr<vio::io::Trajectory> trajectory = vio::io::ReadTrajectory(path);
  if (trajectory.ok() && !trajectory->empty()) {
    const std::string copy = vio::fuzz::ScratchDir() + "/copy.tum";
    if (!vio::io::WriteTum(copy, *trajectory).ok()) std::abort();
    vio::StatusOr<vio::io::Trajectory> again = vio::io::ReadTrajectory(copy);
    if (!again.ok() || again->size() != trajectory->size()) std::abort();
    for (size_t i = 0; i < again->size(); ++i) {
      if ((*again)[i].t_ns != (*trajectory)[i].t_ns) std::abort();
    }
  }
  vio::StatusOr<vio::TimestampNs> t_ns =
      vio::io::ParseSecondsToNs(std::string_view(reinterpret_cast<const char*>(data), size));
  if (t_ns.ok()) {
    vio::StatusOr<vio::TimestampNs> back = vio::io::ParseSecondsToNs(vio::io::FormatNsAsSeconds(*t_ns));
    if (!back.ok() || *back != *t_ns) std::abort();
  }
  return 0;
}
