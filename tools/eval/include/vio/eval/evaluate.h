#pragma once
// One-call trajectory evaluation: associate, align, ATE, RPE, scale; with JSON and text reports.

#include <string>
#include <vector>

#include "vio/core/status.h"
#include "vio/core/time.h"
#include "vio/eval/alignment.h"
#include "vio/eval/trajectory_error.h"
#include "vio/io/json.h"
#include "vio/io/trajectory.h"

namespace vio::eval {

struct EvaluationOptions {
  AlignmentMode alignment = AlignmentMode::kSe3;
  /// Largest stamp difference of a ground-truth/estimate pair (evo's default 10 ms).
  TimestampNs max_dt_ns = 10'000'000;
  RpeOptions rpe;

  Status Validate() const;
};

struct EvaluationResult {
  AlignmentMode alignment = AlignmentMode::kSe3;
  int groundtruth_poses = 0;
  int estimate_poses = 0;
  int matched_poses = 0;
  TimestampNs max_abs_dt_ns = 0;
  /// The alignment applied (identity for kNone; scale 1 unless kSim3).
  Similarity transform;
  /// Scale of a Sim(3) fit whatever `alignment` is, and (scale - 1) in percent; NaN if the fit is
  /// degenerate. A scale > 1 means the estimate is too small.
  double sim3_scale = 0.0;
  double scale_error_percent = 0.0;
  /// RMSE of the ATE translation under that Sim(3) fit (NaN when it is degenerate): the error left
  /// when a global scale error is forgiven.
  double sim3_ate_rmse_m = 0.0;
  /// Ground-truth path length over the pairs, metres.
  double path_length_m = 0.0;
  AbsoluteError ate;
  std::vector<RelativeError> rpe;
  /// Every estimate pose (matched or not) mapped by `transform` into the ground-truth world.
  io::Trajectory aligned_estimate;
};

StatusOr<EvaluationResult> EvaluateTrajectory(const io::Trajectory& groundtruth, const io::Trajectory& estimate,
                                              const EvaluationOptions& options);

/// Flat keys with units: ate_rmse_m, ate_mean_m, ..., matched_poses, alignment, scale, sim3_scale,
/// scale_error_percent, sim3_ate_rmse_m, and
/// "rpe": [{length_m, pairs, trans_rmse_m, trans_mean_percent, rot_mean_deg, ...}].
io::Json ToJson(const EvaluationResult& result);

/// A human-readable table of the same figures.
std::string FormatReport(const EvaluationResult& result);

}  // namespace vio::eval
