#include "vio/core/imu_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <string>

#include "vio/core/so3.h"

namespace vio {
namespace {

std::string StampText(double t) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.9f", t);
  return buffer;
}

}  // namespace

double ImuNeededFrom(double oldest_t_cam, double td, double max_abs_td_s) {
  return oldest_t_cam - std::abs(td) - max_abs_td_s - kImuRetentionMargin;
}

StatusOr<ImuBuffer> ImuBuffer::FromSamples(const std::vector<ImuSample>& samples) {
  ImuBuffer buffer;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (Status s = buffer.Add(samples[i]); !s.ok())
      return Status::Error("sample " + std::to_string(i) + ": " + s.message());
  }
  return buffer;
}

Status ImuBuffer::Add(const ImuSample& sample) {
  const std::string label = "IMU sample at t = " + StampText(sample.t) + " s: ";
  if (!std::isfinite(sample.t)) return Status::Error(label + "time is not finite");
  if (!sample.gyro.allFinite()) return Status::Error(label + "gyro is not finite");
  if (!sample.accel.allFinite()) return Status::Error(label + "accel is not finite");
  if (!samples_.empty() && !(sample.t > samples_.back().t)) {
    return Status::Error(label + "not after the previous one (" + StampText(samples_.back().t) + " s)");
  }
  samples_.push_back(sample);
  return Status::Ok();
}

ImuBuffer::const_iterator ImuBuffer::FirstAtOrAfter(double t) const {
  return std::lower_bound(samples_.begin(), samples_.end(), t,
                          [](const ImuSample& s, double time) { return s.t < time; });
}

ImuBuffer::const_iterator ImuBuffer::After(double t) const {
  return std::upper_bound(samples_.begin(), samples_.end(), t,
                          [](double time, const ImuSample& s) { return time < s.t; });
}

bool ImuBuffer::Covers(double t) const {
  return !samples_.empty() && samples_.front().t <= t && samples_.back().t >= t;
}

std::vector<ImuSample> ImuBuffer::Slice(double t0, double t1) const {
  auto first = After(t0);
  if (first != samples_.begin()) --first;
  auto last = FirstAtOrAfter(t1);
  if (last != samples_.end()) ++last;
  if (last <= first) return {};
  return std::vector<ImuSample>(first, last);
}

std::optional<ImuSample> ImuBuffer::SampleAt(double t) const {
  if (!Covers(t)) return std::nullopt;
  const auto after = FirstAtOrAfter(t);
  if (after->t == t) return *after;
  return InterpolateImu(*std::prev(after), *after, t);
}

double ImuBuffer::LongestGap(double t0, double t1) const {
  const std::vector<ImuSample> s = Slice(t0, t1);
  double gap = 0.0;
  for (size_t i = 1; i < s.size(); ++i) gap = std::max(gap, s[i].t - s[i - 1].t);
  return gap;
}

std::optional<Eigen::Quaterniond> ImuBuffer::IntegrateRotation(double t0, double t1, const Eigen::Vector3d& bg) const {
  if (samples_.size() < 2 || !(t1 > t0) || !Covers(t0) || !Covers(t1)) return std::nullopt;
  auto it = After(t0);
  ImuSample a = InterpolateImu(*std::prev(it), *it, t0);
  Eigen::Quaterniond q_0_1 = Eigen::Quaterniond::Identity();
  for (;; ++it) {
    const ImuSample b = it->t >= t1 ? InterpolateImu(*std::prev(it), *it, t1) : *it;
    const Eigen::Vector3d omega = 0.5 * (a.gyro + b.gyro) - bg;
    q_0_1 = q_0_1 * so3::ExpQuaternion(omega * (b.t - a.t));
    if (b.t >= t1) break;
    a = b;
  }
  return q_0_1.normalized();
}

void ImuBuffer::TrimBefore(double t) {
  while (samples_.size() > 1 && samples_[1].t <= t) samples_.pop_front();
}

}  // namespace vio
