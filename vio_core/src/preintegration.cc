#include "vio/core/preintegration.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "vio/core/so3.h"

namespace vio {
namespace {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Matrix96d = Eigen::Matrix<double, 9, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Interval ends closer than this are one instant: times arrive through int64 ns conversions.
constexpr double kTimeTolerance = 1e-9;  // s

std::string SampleLabel(const std::vector<ImuSample>& samples, size_t index) {
  std::ostringstream out;
  out.precision(9);
  out << "IMU sample " << index << " (t = " << std::fixed << samples[index].t << " s)";
  return out.str();
}

std::string FormatTime(double t) {
  std::ostringstream out;
  out.precision(9);
  out << std::fixed << t << " s";
  return out.str();
}

Status ValidateSamples(const std::vector<ImuSample>& samples) {
  if (samples.size() < 2) {
    return Status::Error("IMU preintegration needs at least 2 samples, got " + std::to_string(samples.size()));
  }
  for (size_t i = 0; i < samples.size(); ++i) {
    const ImuSample& s = samples[i];
    if (!std::isfinite(s.t)) return Status::Error(SampleLabel(samples, i) + ": time is not finite");
    if (!s.gyro.allFinite()) return Status::Error(SampleLabel(samples, i) + ": gyro is not finite");
    if (!s.accel.allFinite()) return Status::Error(SampleLabel(samples, i) + ": accel is not finite");
    if (i > 0 && !(s.t > samples[i - 1].t)) {
      return Status::Error(SampleLabel(samples, i) + ": time is not after " + SampleLabel(samples, i - 1) +
                           "; samples must be strictly increasing");
    }
  }
  return Status::Ok();
}

Status ValidateInterval(const std::vector<ImuSample>& samples, double t_begin, double t_end) {
  if (!std::isfinite(t_begin) || !std::isfinite(t_end)) {
    return Status::Error("IMU preintegration interval [" + FormatTime(t_begin) + ", " + FormatTime(t_end) +
                         "] is not finite");
  }
  if (!(t_end > t_begin)) {
    return Status::Error("IMU preintegration interval: t_end = " + FormatTime(t_end) +
                         " is not after t_begin = " + FormatTime(t_begin));
  }
  if (samples.front().t > t_begin) {
    return Status::Error("IMU samples do not cover t_begin = " + FormatTime(t_begin) + ": first " +
                         SampleLabel(samples, 0) + " is later");
  }
  if (samples.back().t < t_end) {
    return Status::Error("IMU samples do not cover t_end = " + FormatTime(t_end) + ": last " +
                         SampleLabel(samples, samples.size() - 1) + " is earlier");
  }
  return Status::Ok();
}

// Index of the first sample at or after `t`; requires sorted samples ending at or after t.
size_t FirstSampleAtOrAfter(const std::vector<ImuSample>& samples, double t) {
  const auto it = std::lower_bound(samples.begin(), samples.end(), t,
                                   [](const ImuSample& sample, double time) { return sample.t < time; });
  return static_cast<size_t>(it - samples.begin());
}

// The sample at `t`, interpolated between the samples that bracket it; `after` is the index of
// the first sample with time >= t.
ImuSample SampleAt(const std::vector<ImuSample>& samples, size_t after, double t) {
  if (samples[after].t == t) return samples[after];
  return InterpolateImu(samples[after - 1], samples[after], t);
}

// Samples strictly inside (t_begin, t_end) with samples interpolated at both ends. Requires validated input.
std::vector<ImuSample> SelectSamples(const std::vector<ImuSample>& samples, double t_begin, double t_end) {
  const size_t first = FirstSampleAtOrAfter(samples, t_begin);
  const size_t last = FirstSampleAtOrAfter(samples, t_end);
  std::vector<ImuSample> selected;
  selected.reserve(last - first + 2);
  selected.push_back(SampleAt(samples, first, t_begin));
  for (size_t i = samples[first].t == t_begin ? first + 1 : first; i < last; ++i) selected.push_back(samples[i]);
  selected.push_back(SampleAt(samples, last, t_end));
  return selected;
}

// One midpoint step of the deltas and its linearization: error-state [dtheta, dv, dp] at the
// step's end with respect to its start (A) and to the biases [dbg, dba] held over it (B).
// Perturbations act on the right: dR -> dR Exp(dtheta), bg -> bg + dbg.
struct MidpointStep {
  Eigen::Quaterniond dq_step;    // rotation over the step
  Eigen::Vector3d dv_increment;  // in the frame at t_begin
  Eigen::Vector3d dp_increment;
  Matrix9d A = Matrix9d::Identity();
  Matrix96d B = Matrix96d::Zero();
};

// Midpoint rule: the rotation uses the mean rate; the velocity the mean of the specific forces
// rotated by the rotations at both ends of the step.
MidpointStep ComputeMidpointStep(const Eigen::Matrix3d& dR, const Eigen::Vector3d& dv, const ImuSample& s0,
                                 const ImuSample& s1, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  const double dt = s1.t - s0.t;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d phi = (0.5 * (s0.gyro + s1.gyro) - bg) * dt;
  const Eigen::Matrix3d E = so3::Exp(phi);
  const Eigen::Matrix3d Jr = so3::RightJacobian(phi);
  const Eigen::Vector3d f0 = s0.accel - ba;
  const Eigen::Vector3d f1 = s1.accel - ba;
  const Eigen::Vector3d a_mid = 0.5 * dR * (f0 + E * f1);

  const Eigen::Matrix3d da_dtheta = -0.5 * dR * Hat(f0 + E * f1);
  const Eigen::Matrix3d da_dbg = 0.5 * dR * E * Hat(f1) * Jr * dt;
  const Eigen::Matrix3d da_dba = -0.5 * dR * (I + E);

  MidpointStep step;
  step.dq_step = so3::ExpQuaternion(phi);
  step.dv_increment = a_mid * dt;
  step.dp_increment = dv * dt + 0.5 * a_mid * dt * dt;
  step.A.block<3, 3>(0, 0) = E.transpose();
  step.A.block<3, 3>(3, 0) = da_dtheta * dt;
  step.A.block<3, 3>(6, 0) = 0.5 * dt * dt * da_dtheta;
  step.A.block<3, 3>(6, 3) = I * dt;
  step.B.block<3, 3>(0, 0) = -Jr * dt;
  step.B.block<3, 3>(3, 0) = da_dbg * dt;
  step.B.block<3, 3>(3, 3) = da_dba * dt;
  step.B.block<3, 3>(6, 0) = 0.5 * dt * dt * da_dbg;
  step.B.block<3, 3>(6, 3) = 0.5 * dt * dt * da_dba;
  return step;
}

// Discrete noise of one step of `dt` seconds, from the continuous densities.
struct StepNoise {
  Vector6d white_variance;      // [gyro, accel] sample noise, sigma^2 / dt
  Vector6d bias_step_variance;  // [gyro, accel] bias random walk, sigma^2 dt
  // Position variance of the white acceleration's fluctuation inside the step, sigma^2 dt^3 / 12:
  // continuous integration gives dt^3 / 3, the step-averaged noise dt^3 / 4. It is what keeps the
  // covariance of an interval of a single step positive definite.
  double intra_step_position_variance = 0.0;
};

StepNoise DiscreteNoise(const ImuNoise& noise, double dt) {
  StepNoise step_noise;
  const double accel_variance = std::pow(noise.AccelSampleSigma(dt), 2);
  step_noise.white_variance << Eigen::Vector3d::Constant(std::pow(noise.GyroSampleSigma(dt), 2)),
      Eigen::Vector3d::Constant(accel_variance);
  step_noise.bias_step_variance << Eigen::Vector3d::Constant(std::pow(noise.GyroBiasStepSigma(dt), 2)),
      Eigen::Vector3d::Constant(std::pow(noise.AccelBiasStepSigma(dt), 2));
  step_noise.intra_step_position_variance = accel_variance * std::pow(dt, 4) / 12.0;
  return step_noise;
}

// P <- F P F^T + Q with F = [A B; 0 I], written block-wise because F is sparse; lazyProduct
// because Eigen's blocked GEMM costs more than it saves at these sizes. Measurement
// white noise enters a step exactly like a bias offset held over the step (through B); the bias
// states take a random-walk step.
void PropagateCovariance(const MidpointStep& step, const StepNoise& noise, Matrix15d* covariance) {
  auto Pxx = covariance->block<9, 9>(0, 0);
  auto Pxb = covariance->block<9, 6>(0, 9);
  auto Pbb = covariance->block<6, 6>(9, 9);
  const Matrix96d APxb = step.A.lazyProduct(Pxb);
  const Eigen::Matrix<double, 6, 6> bias_and_white =
      Pbb + Eigen::Matrix<double, 6, 6>(noise.white_variance.asDiagonal());
  const Matrix96d BPbw = step.B.lazyProduct(bias_and_white);
  const Matrix9d APxx = step.A.lazyProduct(Pxx);
  const Matrix9d cross = APxb.lazyProduct(step.B.transpose());
  const Matrix9d new_Pxx =
      APxx.lazyProduct(step.A.transpose()) + cross + cross.transpose() + BPbw.lazyProduct(step.B.transpose());
  Pxx = new_Pxx;
  Pxx.block<3, 3>(6, 6).diagonal().array() += noise.intra_step_position_variance;
  const Matrix96d new_Pxb = APxb + step.B.lazyProduct(Pbb);
  Pxb = new_Pxb;
  covariance->block<6, 9>(9, 0) = Pxb.transpose();
  Pbb.diagonal() += noise.bias_step_variance;
}

// The intervals between consecutive samples longer than `min_interval_s`, clipped to [t_begin, t_end].
std::vector<std::pair<double, double>> FindGaps(const std::vector<ImuSample>& samples, double t_begin, double t_end,
                                                double min_interval_s) {
  std::vector<std::pair<double, double>> gaps;
  for (size_t i = 1; i < samples.size(); ++i) {
    if (!(samples[i].t - samples[i - 1].t > min_interval_s)) continue;
    const double begin = std::max(samples[i - 1].t, t_begin), end = std::min(samples[i].t, t_end);
    if (end > begin) gaps.emplace_back(begin, end);
  }
  return gaps;
}

// Whether the step [t0, t1] lies inside one of `gaps`: a step never straddles a gap's end, since
// every input sample is a step boundary.
bool InsideGap(const std::vector<std::pair<double, double>>& gaps, double t0, double t1) {
  for (const auto& [begin, end] : gaps) {
    if (t0 >= begin - kTimeTolerance && t1 <= end + kTimeTolerance) return true;
  }
  return false;
}

}  // namespace

Status ImuGapNoise::Validate() const {
  if (std::isinf(min_interval_s) && min_interval_s > 0.0) return Status::Ok();
  if (!(std::isfinite(min_interval_s) && min_interval_s > 0.0)) {
    return Status::Error("gap noise: min_interval_s must be > 0");
  }
  if (!(std::isfinite(gyro_noise_density) && gyro_noise_density > 0.0)) {
    return Status::Error("gap noise: gyro_noise_density must be finite and > 0");
  }
  if (!(std::isfinite(accel_noise_density) && accel_noise_density > 0.0)) {
    return Status::Error("gap noise: accel_noise_density must be finite and > 0");
  }
  return Status::Ok();
}

bool ImuGapNoise::operator==(const ImuGapNoise& other) const {
  return min_interval_s == other.min_interval_s && gyro_noise_density == other.gyro_noise_density &&
         accel_noise_density == other.accel_noise_density;
}

StatusOr<ImuPreintegration> ImuPreintegration::Create(const std::vector<ImuSample>& samples, double t_begin,
                                                      double t_end, const ImuNoise& noise, const Eigen::Vector3d& bg,
                                                      const Eigen::Vector3d& ba, const ImuGapNoise& gap_noise) {
  if (const Status s = noise.Validate(); !s.ok()) return Status::Error("IMU preintegration noise: " + s.message());
  if (const Status s = gap_noise.Validate(); !s.ok()) return Status::Error("IMU preintegration: " + s.message());
  if (!bg.allFinite() || !ba.allFinite()) {
    return Status::Error("IMU preintegration: linearization biases are not finite");
  }
  if (const Status s = ValidateSamples(samples); !s.ok()) return s;
  if (const Status s = ValidateInterval(samples, t_begin, t_end); !s.ok()) return s;

  ImuPreintegration result;
  result.t_begin_ = t_begin;
  result.t_end_ = t_end;
  result.noise_ = noise;
  result.gap_noise_ = gap_noise;
  result.gaps_ = FindGaps(samples, t_begin, t_end, gap_noise.min_interval_s);
  result.samples_ = SelectSamples(samples, t_begin, t_end);
  result.bg_ = bg;
  result.ba_ = ba;
  result.Integrate();
  return result;
}

void ImuPreintegration::Integrate() {
  delta_q_.setIdentity();
  delta_v_.setZero();
  delta_p_.setZero();
  covariance_.setZero();
  Matrix96d bias_jacobian = Matrix96d::Zero();
  ImuNoise across_gap = noise_;
  across_gap.gyro_noise_density = gap_noise_.gyro_noise_density;
  across_gap.accel_noise_density = gap_noise_.accel_noise_density;

  for (size_t k = 0; k + 1 < samples_.size(); ++k) {
    const ImuSample& s0 = samples_[k];
    const ImuSample& s1 = samples_[k + 1];
    const MidpointStep step = ComputeMidpointStep(delta_q_.toRotationMatrix(), delta_v_, s0, s1, bg_, ba_);
    delta_p_ += step.dp_increment;
    delta_v_ += step.dv_increment;
    delta_q_ = (delta_q_ * step.dq_step).normalized();

    const bool in_gap = !gaps_.empty() && InsideGap(gaps_, s0.t, s1.t);
    PropagateCovariance(step, DiscreteNoise(in_gap ? across_gap : noise_, s1.t - s0.t), &covariance_);

    const Matrix96d next_bias_jacobian = step.A.lazyProduct(bias_jacobian) + step.B;
    bias_jacobian = next_bias_jacobian;
  }
  const Matrix15d symmetric = 0.5 * (covariance_ + covariance_.transpose());
  covariance_ = symmetric;

  dR_dbg_ = bias_jacobian.block<3, 3>(0, 0);
  dv_dbg_ = bias_jacobian.block<3, 3>(3, 0);
  dv_dba_ = bias_jacobian.block<3, 3>(3, 3);
  dp_dbg_ = bias_jacobian.block<3, 3>(6, 0);
  dp_dba_ = bias_jacobian.block<3, 3>(6, 3);
}

Eigen::Quaterniond ImuPreintegration::CorrectedDeltaQ(const Eigen::Vector3d& bg) const {
  return (delta_q_ * so3::ExpQuaternion(dR_dbg_ * (bg - bg_))).normalized();
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaV(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const {
  return delta_v_ + dv_dbg_ * (bg - bg_) + dv_dba_ * (ba - ba_);
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaP(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const {
  return delta_p_ + dp_dbg_ * (bg - bg_) + dp_dba_ * (ba - ba_);
}

void ImuPreintegration::Reintegrate(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  bg_ = bg;
  ba_ = ba;
  Integrate();
}

bool ImuPreintegration::ReintegrateIfNeeded(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba, double gyro_threshold,
                                            double accel_threshold) {
  if ((bg - bg_).norm() <= gyro_threshold && (ba - ba_).norm() <= accel_threshold) return false;
  Reintegrate(bg, ba);
  return true;
}

namespace {

bool SameNoiseModel(const ImuNoise& a, const ImuNoise& b) {
  return a.gyro_noise_density == b.gyro_noise_density && a.gyro_random_walk == b.gyro_random_walk &&
         a.accel_noise_density == b.accel_noise_density && a.accel_random_walk == b.accel_random_walk;
}

}  // namespace

Status ImuPreintegration::Append(const ImuPreintegration& next) {
  if (std::abs(next.t_begin_ - t_end_) > kTimeTolerance) {
    return Status::Error("IMU preintegration Append: next interval starts at " + FormatTime(next.t_begin_) +
                         " but this one ends at " + FormatTime(t_end_));
  }
  if (!SameNoiseModel(noise_, next.noise_) || !(gap_noise_ == next.gap_noise_)) {
    return Status::Error("IMU preintegration Append: the next interval (from " + FormatTime(next.t_begin_) +
                         ") was integrated with another IMU noise model");
  }
  // Both hold a sample at the shared instant; this one's is kept.
  for (size_t i = 1; i < next.samples_.size(); ++i) {
    if (next.samples_[i].t > samples_.back().t) samples_.push_back(next.samples_[i]);
  }
  gaps_.insert(gaps_.end(), next.gaps_.begin(), next.gaps_.end());
  t_end_ = next.t_end_;
  Integrate();
  return Status::Ok();
}

NavState ImuPreintegration::Predict(const NavState& state_i, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba,
                                    const Eigen::Vector3d& g_w) const {
  const double t = dt();
  const Eigen::Matrix3d R_w_i = state_i.q_w_b.toRotationMatrix();
  NavState state_j;
  state_j.q_w_b = (state_i.q_w_b * CorrectedDeltaQ(bg)).normalized();
  state_j.v_w_b = state_i.v_w_b + g_w * t + R_w_i * CorrectedDeltaV(bg, ba);
  state_j.p_w_b = state_i.p_w_b + state_i.v_w_b * t + 0.5 * g_w * t * t + R_w_i * CorrectedDeltaP(bg, ba);
  return state_j;
}

}  // namespace vio
