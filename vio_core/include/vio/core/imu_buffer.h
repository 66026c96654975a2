#pragma once
// The one IMU buffer: samples in strictly increasing time, checked on the way in, and the reads
// the stages make of them (coverage, slices for preintegration, interpolated samples, gaps, gyro
// rotation). Who owns it: the caller of the stages. VioPipeline holds the one buffer, fills it in
// AddImu and trims it (TrimBefore(ImuNeededFrom(...))); the initializer and the estimators hold
// no IMU and read this buffer through the const ImuBuffer& their calls take. A direct user of a
// stage owns an ImuBuffer and passes it likewise. Not thread-safe.

#include <cstddef>
#include <deque>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/imu.h"
#include "vio/core/status.h"

namespace vio {

/// IMU kept before the oldest frame that may still need it, beyond the time-offset bounds (s):
/// covers the integration step around the first sample.
constexpr double kImuRetentionMargin = 0.1;

/// The oldest IMU time a frame at camera time >= `oldest_t_cam` can need when td is within
/// `max_abs_td_s` of the guess `td`, less kImuRetentionMargin: what to TrimBefore().
double ImuNeededFrom(double oldest_t_cam, double td, double max_abs_td_s);

class ImuBuffer {
 public:
  using const_iterator = std::deque<ImuSample>::const_iterator;

  /// A buffer holding `samples`, each checked as by Add().
  static StatusOr<ImuBuffer> FromSamples(const std::vector<ImuSample>& samples);

  /// Appends a sample; rejects (kInvalidArgument, naming the stamp and what is wrong, buffer
  /// unchanged) a non-finite time, gyro or accel, or a time not after the newest sample's.
  Status Add(const ImuSample& sample);

  bool empty() const { return samples_.empty(); }
  std::size_t size() const { return samples_.size(); }
  const ImuSample& front() const { return samples_.front(); }
  const ImuSample& back() const { return samples_.back(); }
  const ImuSample& operator[](std::size_t i) const { return samples_[i]; }
  const_iterator begin() const { return samples_.begin(); }
  const_iterator end() const { return samples_.end(); }

  /// The first sample stamped after t (end() if none).
  const_iterator After(double t) const;

  /// Some sample at or before t and some at or after it.
  bool Covers(double t) const;

  /// The samples spanning [t0, t1]: from the last one at or before t0 (a sample stamped exactly
  /// t0 starts the slice) to the first one at or after t1, clipped to the buffer. What
  /// ImuPreintegration::Create takes: it interpolates the end samples itself, and an extra
  /// sample before one stamped exactly t0 would change nothing there.
  std::vector<ImuSample> Slice(double t0, double t1) const;

  /// The sample at t: the stored one when stamped exactly t, else interpolated between the two
  /// around it (InterpolateImu); unset unless Covers(t).
  std::optional<ImuSample> SampleAt(double t) const;

  /// Longest time between consecutive samples of Slice(t0, t1) (0 with fewer than two): a gap
  /// straddling t0 or t1 counts whole.
  double LongestGap(double t0, double t1) const;

  /// Rotation of the body at t1 in the body at t0 (q_0_1) from the gyro less `bg`, midpoint rule
  /// over the samples with interpolated ends; unset unless t1 > t0 and the buffer covers both.
  std::optional<Eigen::Quaterniond> IntegrateRotation(double t0, double t1, const Eigen::Vector3d& bg) const;

  /// Drops the samples not needed from t on: keeps the last sample at or before t (so Covers(t)
  /// holds if it did) and every later one.
  void TrimBefore(double t);

  void Clear() { samples_.clear(); }

 private:
  /// First sample with time >= t.
  const_iterator FirstAtOrAfter(double t) const;

  std::deque<ImuSample> samples_;
};

}  // namespace vio
