#pragma once
// Absolute (ATE) and relative (RPE) trajectory errors of an aligned estimate.

#include <limits>
#include <vector>

#include "vio/core/status.h"
#include "vio/io/trajectory.h"

namespace vio::eval {

/// Summary of a set of non-negative errors; all NaN when `count` is 0. `std` is the population
/// standard deviation and `median` averages the two middle values of an even count (as numpy).
struct ErrorStatistics {
  int count = 0;
  double rmse = std::numeric_limits<double>::quiet_NaN();
  double mean = std::numeric_limits<double>::quiet_NaN();
  double median = std::numeric_limits<double>::quiet_NaN();
  double std = std::numeric_limits<double>::quiet_NaN();
  double min = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};

ErrorStatistics ComputeStatistics(std::vector<double> values);

/// Per-pose errors between paired poses (groundtruth[i] with estimate[i], both in g).
struct AbsoluteError {
  ErrorStatistics translation_m;  ///< |p_g_b(est) - p_g_b(gt)|
  ErrorStatistics rotation_deg;   ///< angle of R_gt^T * R_est
};

/// `groundtruth` and `aligned_estimate` must have equal sizes (pairs from AssociateByStamp).
AbsoluteError ComputeAte(const io::Trajectory& groundtruth, const io::Trajectory& aligned_estimate);

/// Length of the polyline through the positions, in metres.
double PathLength(const io::Trajectory& trajectory);

/// Relative error over sub-trajectories, as rpg_trajectory_evaluation (Zhang & Scaramuzza, IROS 2018)
/// defines it: lengths are distances travelled along the ground-truth path of the pairs; from each
/// pair i the end pair j is the one whose travelled distance from i is closest to the length, and it
/// is used only if that distance is within `max_length_mismatch` * length.
struct RpeOptions {
  /// Sub-trajectory lengths in metres; empty means `path_fractions` of the ground-truth path length.
  std::vector<double> lengths_m;
  std::vector<double> path_fractions = {0.1, 0.2, 0.3, 0.4, 0.5};
  /// rpg_trajectory_evaluation's 20 %.
  double max_length_mismatch = 0.2;

  Status Validate() const;
};

struct RelativeError {
  double length_m = 0.0;
  ErrorStatistics translation_m;        ///< |relative translation error|, metres
  ErrorStatistics translation_percent;  ///< translation_m / length_m * 100
  ErrorStatistics rotation_deg;         ///< angle of the relative rotation error
};

/// One entry per length, in the order of the lengths. A length that no pair spans has count 0.
/// Without `lengths_m`, a ground-truth path of zero length gives no entries.
/// `groundtruth` and `aligned_estimate` must have equal sizes (pairs from AssociateByStamp).
StatusOr<std::vector<RelativeError>> ComputeRpe(const io::Trajectory& groundtruth,
                                                const io::Trajectory& aligned_estimate, const RpeOptions& options);

}  // namespace vio::eval
