#pragma once
// Order statistics of samples (errors, timings) for tests, tools and summaries.

#include <vector>

namespace vio {

/// Percentile of `values` at q in [0, 1] (clamped), linearly interpolated between the two nearest
/// order statistics (numpy's default): q = 0 is the minimum, q = 1 the maximum. NaN when empty.
double Percentile(std::vector<double> values, double q);

/// Percentile(values, 0.5): the middle value, or the mean of the two middle values of an even count.
double Median(std::vector<double> values);

}  // namespace vio
