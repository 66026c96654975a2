#pragma once
// Processor time of the calling thread, for timings that stay meaningful when other processes
// share the CPU (wall-clock figures on a loaded machine are not).

#include <ctime>

namespace vio {

/// CPU time consumed by the calling thread so far (ms; CLOCK_THREAD_CPUTIME_ID).
inline double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

}  // namespace vio
