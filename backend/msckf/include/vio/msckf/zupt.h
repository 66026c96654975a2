#pragma once
// Zero-velocity update (ZUPT) of the MSCKF: at a standstill the IMU state itself is measured.
//
// While the platform stands still, the clones stop moving, no feature triangulates (its rays are
// parallel) and the visual update has nothing to give. Standing still is a measurement of its own:
//   v_w_b = 0,
//   each IMU sample k since the previous base frame:  gyro_k = bg + n_g,
//                                                      accel_k = ba - R_w_b^T g_w + n_a
// (at rest the accelerometer reads the reaction to gravity, R_w_b^T (a_w - g_w) with a_w = 0).
// With the state's perturbations (vio/msckf/state.h: R = R_hat Exp(dtheta)),
//   R^T g_w = Exp(-dtheta) R_hat^T g_w ~ R_hat^T g_w + [R_hat^T g_w]_x dtheta,
// so the rows' Jacobians are  d v / d dv = I,  d gyro / d dbg = I,  d accel / d dba = I,
// d accel / d dtheta = -[R_hat^T g_w]_x. The noise is the velocity sigma (an option: how still
// "still" is) and the IMU's discrete white noise per sample (density / sqrt(sample period)).
//
// The rows whiten to unit noise; the chi-square test of the whitened residual against
// H P H^T + I decides, with the visual detector (vio/msckf/msckf.h), whether the frame is a standstill.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "vio/core/imu.h"
#include "vio/core/tracked_frame.h"
#include "vio/msckf/state.h"

namespace vio::msckf {

/// The zero-velocity measurement's prediction h(x), residual r = z - h(x) and Jacobian H = dh/dx
/// with respect to the IMU error state (kImuDim columns), unwhitened, with each row's noise std.
struct ZeroVelocityMeasurement {
  Eigen::VectorXd residual;
  Eigen::MatrixXd H;      ///< rows x kImuDim
  Eigen::VectorXd sigma;  ///< per row
};

/// Rows: velocity (3), then gyro (3) and accel (3) of each sample in `samples` (those the caller
/// chose: the ones since the previous base frame). `sample_period_s` sets the samples' discrete noise,
/// `imu_noise_scale` multiplies it (a platform at rest shakes more than its IMU's white noise).
ZeroVelocityMeasurement MakeZeroVelocityMeasurement(const ImuState& state, const std::vector<ImuSample>& samples,
                                                    const ImuNoise& noise, double sample_period_s,
                                                    double velocity_sigma, const Eigen::Vector3d& g_w,
                                                    double imu_noise_scale = 1.0);

/// Median distance (pixels) between the pixels of the features present in both frames (matched by
/// id); unset when fewer than `min_common` are.
std::optional<double> MedianPixelDisparity(const std::vector<FeatureObservation>& previous,
                                           const std::vector<FeatureObservation>& current, int min_common);

}  // namespace vio::msckf
