#include "vio/eval/trajectory_error.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glog/logging.h>

#include "vio/core/so3.h"

namespace vio::eval {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

/// Travelled distance from the first pose to each pose, metres.
std::vector<double> CumulativeDistances(const io::Trajectory& trajectory) {
  std::vector<double> distances(trajectory.size(), 0.0);
  for (size_t i = 1; i < trajectory.size(); ++i) {
    distances[i] = distances[i - 1] + (trajectory[i].T_w_b.p() - trajectory[i - 1].T_w_b.p()).norm();
  }
  return distances;
}

/// Index j >= i whose distance is closest to distances[i] + length (earliest on ties), or -1 when
/// the closest is `max_mismatch` or more away. `distances` is non-decreasing.
long FindEndIndex(const std::vector<double>& distances, size_t i, double length, double max_mismatch) {
  const double target = distances[i] + length;
  const auto begin = distances.begin() + static_cast<long>(i);
  const auto above = std::lower_bound(begin, distances.end(), target);
  long best = -1;
  double best_error = max_mismatch;
  if (above != begin) {
    // The last value below the target may repeat (a pause); its first occurrence is the earliest.
    const auto below = std::lower_bound(begin, distances.end(), *(above - 1));
    if (target - *below < best_error) {
      best = below - distances.begin();
      best_error = target - *below;
    }
  }
  if (above != distances.end() && *above - target < best_error) best = above - distances.begin();
  return best;
}

RelativeError ComputeRpeAtLength(const io::Trajectory& groundtruth, const io::Trajectory& estimate,
                                 const std::vector<double>& distances, double length, double max_mismatch) {
  std::vector<double> translation_m;
  std::vector<double> rotation_deg;
  for (size_t i = 0; i < groundtruth.size(); ++i) {
    const long j = FindEndIndex(distances, i, length, max_mismatch * length);
    if (j < 0) continue;
    const Pose gt_i_j = groundtruth[i].T_w_b.Inverse() * groundtruth[static_cast<size_t>(j)].T_w_b;
    const Pose est_i_j = estimate[i].T_w_b.Inverse() * estimate[static_cast<size_t>(j)].T_w_b;
    const Pose error = gt_i_j.Inverse() * est_i_j;
    translation_m.push_back(error.p().norm());
    rotation_deg.push_back(so3::AngularDistance(gt_i_j.q(), est_i_j.q()) * kRadToDeg);
  }
  RelativeError result;
  result.length_m = length;
  std::vector<double> translation_percent(translation_m.size());
  std::transform(translation_m.begin(), translation_m.end(), translation_percent.begin(),
                 [length](double e) { return e / length * 100.0; });
  result.translation_m = ComputeStatistics(std::move(translation_m));
  result.translation_percent = ComputeStatistics(std::move(translation_percent));
  result.rotation_deg = ComputeStatistics(std::move(rotation_deg));
  return result;
}

}  // namespace

ErrorStatistics ComputeStatistics(std::vector<double> values) {
  ErrorStatistics stats;
  if (values.empty()) return stats;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  double sum = 0.0;
  double sum_squares = 0.0;
  for (const double v : values) {
    sum += v;
    sum_squares += v * v;
  }
  stats.count = static_cast<int>(n);
  stats.mean = sum / static_cast<double>(n);
  stats.rmse = std::sqrt(sum_squares / static_cast<double>(n));
  double sum_deviation_squares = 0.0;
  for (const double v : values) sum_deviation_squares += (v - stats.mean) * (v - stats.mean);
  stats.std = std::sqrt(sum_deviation_squares / static_cast<double>(n));
  stats.median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  stats.min = values.front();
  stats.max = values.back();
  return stats;
}

AbsoluteError ComputeAte(const io::Trajectory& groundtruth, const io::Trajectory& aligned_estimate) {
  CHECK_EQ(groundtruth.size(), aligned_estimate.size());
  std::vector<double> translation_m(groundtruth.size());
  std::vector<double> rotation_deg(groundtruth.size());
  for (size_t i = 0; i < groundtruth.size(); ++i) {
    translation_m[i] = (aligned_estimate[i].T_w_b.p() - groundtruth[i].T_w_b.p()).norm();
    rotation_deg[i] = so3::AngularDistance(groundtruth[i].T_w_b.q(), aligned_estimate[i].T_w_b.q()) * kRadToDeg;
  }
  return {ComputeStatistics(std::move(translation_m)), ComputeStatistics(std::move(rotation_deg))};
}

double PathLength(const io::Trajectory& trajectory) {
  return trajectory.empty() ? 0.0 : CumulativeDistances(trajectory).back();
}

Status RpeOptions::Validate() const {
  for (const double length : lengths_m) {
    if (!(length > 0.0) || !std::isfinite(length)) {
      return Status::Error("rpe.lengths_m: " + std::to_string(length) + " is not a positive length");
    }
  }
  for (const double fraction : path_fractions) {
    if (!(fraction > 0.0 && fraction <= 1.0)) {
      return Status::Error("rpe.path_fractions: " + std::to_string(fraction) + " is not in (0, 1]");
    }
  }
  if (!(max_length_mismatch > 0.0 && max_length_mismatch < 1.0)) {
    return Status::Error("rpe.max_length_mismatch: " + std::to_string(max_length_mismatch) + " is not in (0, 1)");
  }
  return Status::Ok();
}

StatusOr<std::vector<RelativeError>> ComputeRpe(const io::Trajectory& groundtruth,
                                                const io::Trajectory& aligned_estimate, const RpeOptions& options) {
  CHECK_EQ(groundtruth.size(), aligned_estimate.size());
  if (Status status = options.Validate(); !status.ok()) return status;
  const std::vector<double> distances = CumulativeDistances(groundtruth);
  const double path_length = distances.empty() ? 0.0 : distances.back();
  std::vector<double> lengths = options.lengths_m;
  if (lengths.empty() && path_length > 0.0) {
    for (const double fraction : options.path_fractions) lengths.push_back(fraction * path_length);
  }
  std::vector<RelativeError> errors;
  errors.reserve(lengths.size());
  for (const double length : lengths) {
    errors.push_back(ComputeRpeAtLength(groundtruth, aligned_estimate, distances, length, options.max_length_mismatch));
  }
  return errors;
}

}  // namespace vio::eval
