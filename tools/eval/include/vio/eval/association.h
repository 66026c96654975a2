#pragma once
// Pairing estimated poses with ground-truth poses by time stamp.

#include "vio/core/time.h"
#include "vio/io/trajectory.h"

namespace vio::eval {

/// Poses paired by stamp: groundtruth[i] and estimate[i] belong together; both keep their own stamps.
struct MatchedTrajectories {
  io::Trajectory groundtruth;
  io::Trajectory estimate;
  TimestampNs max_abs_dt_ns = 0;  ///< Largest |t_est - t_gt| among the pairs.
};

/// Pairs every estimate pose with the ground-truth pose nearest in time, if within `max_dt_ns`
/// (inclusive). Pairs are one-to-one and monotone: when several estimates pick the same
/// ground-truth pose, only the closest (the earliest on ties) keeps it. Inputs must be strictly
/// increasing in time (as io::ReadTrajectory guarantees).
MatchedTrajectories AssociateByStamp(const io::Trajectory& groundtruth, const io::Trajectory& estimate,
                                     TimestampNs max_dt_ns);

}  // namespace vio::eval
