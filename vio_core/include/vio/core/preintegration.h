#pragma once
// On-manifold IMU preintegration (Forster et al., TRO 2017) between two arbitrary times.
//
// Between IMU times t_i and t_j the preintegrated deltas are expressed in the body frame at t_i:
//   R_i^T R_j                             = dR
//   R_i^T (v_j - v_i - g dt)              = dv
//   R_i^T (p_j - p_i - v_i dt - g dt^2/2) = dp
// Midpoint integration; the samples bracketing t_i and t_j are linearly interpolated.
//
// Error-state order of the 15x15 covariance and of all Jacobians:
//   [ dtheta (0-2), dv (3-5), dp (6-8), dbg (9-11), dba (12-14) ].

#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/imu.h"
#include "vio/core/status.h"

namespace vio {

using Matrix15d = Eigen::Matrix<double, 15, 15>;

/// How readings that never arrived are integrated. Where two consecutive input samples are more
/// than min_interval_s apart, the readings across the gap are the linear interpolation between
/// them, which is only a guess of the motion: the steps inside such a gap take these white-noise
/// densities instead of the sensor's (the bias random walks stay the sensor's). The deltas are
/// unchanged; only the covariance grows, so a factor across a gap weighs what the interpolation
/// can know (e.g. 1 m/s^2/sqrt(Hz): 0.7 m/s of velocity uncertainty after 0.5 s). The default
/// (min_interval_s infinite) treats every interval as measured.
struct ImuGapNoise {
  double min_interval_s = std::numeric_limits<double>::infinity();
  double gyro_noise_density = 0.0;   ///< rad / s / sqrt(Hz), > 0 when min_interval_s is finite
  double accel_noise_density = 0.0;  ///< m / s^2 / sqrt(Hz), > 0 when min_interval_s is finite

  /// min_interval_s > 0 (or infinite); finite densities > 0 when it is finite.
  Status Validate() const;
  bool operator==(const ImuGapNoise& other) const;
};

/// A navigation state of the body in world: used for prediction and residuals.
struct NavState {
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();
};

class ImuPreintegration {
 public:
  /// Integrates `samples` (IMU time, strictly increasing) over [t_begin, t_end] with the
  /// bias linearization point (bg, ba). The samples must cover [t_begin, t_end]. Intervals of
  /// `samples` longer than gap_noise.min_interval_s are gaps (see ImuGapNoise).
  static StatusOr<ImuPreintegration> Create(const std::vector<ImuSample>& samples, double t_begin, double t_end,
                                            const ImuNoise& noise, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba,
                                            const ImuGapNoise& gap_noise = ImuGapNoise());

  double t_begin() const { return t_begin_; }
  double t_end() const { return t_end_; }
  double dt() const { return t_end_ - t_begin_; }

  const Eigen::Quaterniond& delta_q() const { return delta_q_; }
  const Eigen::Vector3d& delta_v() const { return delta_v_; }
  const Eigen::Vector3d& delta_p() const { return delta_p_; }
  /// Covariance of [Log(dR^T dR_true), dv_true - dv, dp_true - dp, bg(t_end) - bg(t_begin),
  /// ba(t_end) - ba(t_begin)]: the signs of a residual "deltas implied by the states minus
  /// preintegrated deltas" with bias residual b_j - b_i. Units rad, m/s, m, rad/s, m/s^2 (squared).
  const Matrix15d& covariance() const { return covariance_; }
  /// d(delta)/d(bias) blocks, rows [dtheta, dv, dp], at the linearization biases.
  const Eigen::Matrix3d& dR_dbg() const { return dR_dbg_; }
  const Eigen::Matrix3d& dv_dbg() const { return dv_dbg_; }
  const Eigen::Matrix3d& dv_dba() const { return dv_dba_; }
  const Eigen::Matrix3d& dp_dbg() const { return dp_dbg_; }
  const Eigen::Matrix3d& dp_dba() const { return dp_dba_; }
  const Eigen::Vector3d& linearization_bg() const { return bg_; }
  const Eigen::Vector3d& linearization_ba() const { return ba_; }

  /// Deltas corrected to first order for biases (bg, ba).
  Eigen::Quaterniond CorrectedDeltaQ(const Eigen::Vector3d& bg) const;
  Eigen::Vector3d CorrectedDeltaV(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const;
  Eigen::Vector3d CorrectedDeltaP(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const;

  /// Re-integrates from the stored samples with a new linearization point.
  void Reintegrate(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba);
  /// Re-integrates when the bias change exceeds the thresholds (first order is then too coarse).
  /// Returns true when it re-integrated.
  bool ReintegrateIfNeeded(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba, double gyro_threshold = 1e-2,
                           double accel_threshold = 1e-1);

  /// Appends the interval of `next` (which must start where this ends and share this noise and gap model)
  /// by re-integration, keeping this linearization point: used when a frame is dropped from a window.
  Status Append(const ImuPreintegration& next);

  /// State at t_end predicted from `state_i` at t_begin, biases (bg, ba), world gravity g_w.
  NavState Predict(const NavState& state_i, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba,
                   const Eigen::Vector3d& g_w) const;

  /// Samples used, boundary samples interpolated to t_begin and t_end.
  const std::vector<ImuSample>& samples() const { return samples_; }
  const ImuNoise& noise() const { return noise_; }
  const ImuGapNoise& gap_noise() const { return gap_noise_; }
  /// The gaps inside [t_begin, t_end] (clipped to it), in time order: integrated with gap_noise().
  const std::vector<std::pair<double, double>>& gaps() const { return gaps_; }

 private:
  ImuPreintegration() = default;
  void Integrate();

  double t_begin_ = 0.0;
  double t_end_ = 0.0;
  ImuNoise noise_;
  ImuGapNoise gap_noise_;
  std::vector<std::pair<double, double>> gaps_;
  std::vector<ImuSample> samples_;
  Eigen::Vector3d bg_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond delta_q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d delta_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d delta_p_ = Eigen::Vector3d::Zero();
  Matrix15d covariance_ = Matrix15d::Zero();
  Eigen::Matrix3d dR_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dba_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dba_ = Eigen::Matrix3d::Zero();
};

}  // namespace vio
