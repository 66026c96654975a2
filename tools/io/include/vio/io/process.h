#pragma once
// Facts about the running process that benchmarks report.

namespace vio::io {

/// Peak resident set size of this process so far (MiB), from getrusage(2); 0 when the platform
/// does not report it. The figure never decreases, so sampling it over a run shows when memory grew.
double PeakRssMb();

}  // namespace vio::io
