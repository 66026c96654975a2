#pragma once
// Facts about the running process that benchmarks report.

namespace vio::io {

/// Peak resident set size of this process so far (MiB), from getrusage(2); 0 when the platform
/// does not report it. The figure never decreases, so sampling it over a run shows when memory grew.
double PeakRssMb();

/// Resident set size of this process now (MiB), from /proc/self/status (VmRSS); 0 where there is
/// no such file. Unlike the peak it falls when memory is returned, so it shows a leak's slope.
double CurrentRssMb();

}  // namespace vio::io
