#include "vio/eval/association.h"

#include <cstdlib>

namespace vio::eval {
namespace {

TimestampNs AbsDiff(TimestampNs a, TimestampNs b) { return a > b ? a - b : b - a; }

}  // namespace

MatchedTrajectories AssociateByStamp(const io::Trajectory& groundtruth, const io::Trajectory& estimate,
                                     TimestampNs max_dt_ns) {
  struct Pair {
    size_t gt;
    size_t est;
    TimestampNs dt;
  };
  std::vector<Pair> pairs;
  size_t gt = 0;
  for (size_t est = 0; est < estimate.size() && !groundtruth.empty(); ++est) {
    const TimestampNs t = estimate[est].t_ns;
    // Both sequences increase, so the nearest ground-truth index never moves backwards.
    while (gt + 1 < groundtruth.size() && groundtruth[gt + 1].t_ns <= t) ++gt;
    size_t nearest = gt;
    if (gt + 1 < groundtruth.size() && AbsDiff(groundtruth[gt + 1].t_ns, t) < AbsDiff(groundtruth[gt].t_ns, t)) {
      nearest = gt + 1;
    }
    const TimestampNs dt = AbsDiff(groundtruth[nearest].t_ns, t);
    if (dt > max_dt_ns) continue;
    if (!pairs.empty() && pairs.back().gt == nearest) {
      if (dt < pairs.back().dt) pairs.back() = {nearest, est, dt};
      continue;
    }
    pairs.push_back({nearest, est, dt});
  }

  MatchedTrajectories matched;
  matched.groundtruth.reserve(pairs.size());
  matched.estimate.reserve(pairs.size());
  for (const Pair& pair : pairs) {
    matched.groundtruth.push_back(groundtruth[pair.gt]);
    matched.estimate.push_back(estimate[pair.est]);
    if (pair.dt > matched.max_abs_dt_ns) matched.max_abs_dt_ns = pair.dt;
  }
  return matched;
}

}  // namespace vio::eval
