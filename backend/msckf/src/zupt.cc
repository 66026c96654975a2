#include "vio/msckf/zupt.h"

#include <algorithm>
#include <unordered_map>

#include "vio/core/so3.h"

namespace vio::msckf {

ZeroVelocityMeasurement MakeZeroVelocityMeasurement(const ImuState& state, const std::vector<ImuSample>& samples,
                                                    const ImuNoise& noise, double sample_period_s,
                                                    double velocity_sigma, const Eigen::Vector3d& g_w,
                                                    double imu_noise_scale) {
  const int rows = 3 + 6 * static_cast<int>(samples.size());
  ZeroVelocityMeasurement m;
  m.residual.resize(rows);
  m.H = Eigen::MatrixXd::Zero(rows, kImuDim);
  m.sigma.resize(rows);
  m.residual.head<3>() = -state.v_w_b;
  m.H.block<3, 3>(0, kImuV).setIdentity();
  m.sigma.head<3>().setConstant(velocity_sigma);
  const Eigen::Vector3d g_b = state.q_w_b.conjugate() * g_w;  // R_hat^T g_w
  const Eigen::Matrix3d d_accel_d_theta = -Hat(g_b);
  const double gyro_sigma = imu_noise_scale * noise.GyroSampleSigma(sample_period_s);
  const double accel_sigma = imu_noise_scale * noise.AccelSampleSigma(sample_period_s);
  for (size_t k = 0; k < samples.size(); ++k) {
    const int row = 3 + 6 * static_cast<int>(k);
    m.residual.segment<3>(row) = samples[k].gyro - state.bg;
    m.residual.segment<3>(row + 3) = samples[k].accel - (state.ba - g_b);
    m.H.block<3, 3>(row, kImuBg).setIdentity();
    m.H.block<3, 3>(row + 3, kImuBa).setIdentity();
    m.H.block<3, 3>(row + 3, kImuTheta) = d_accel_d_theta;
    m.sigma.segment<3>(row).setConstant(gyro_sigma);
    m.sigma.segment<3>(row + 3).setConstant(accel_sigma);
  }
  return m;
}

std::optional<double> MedianPixelDisparity(const std::vector<FeatureObservation>& previous,
                                           const std::vector<FeatureObservation>& current, int min_common) {
  std::unordered_map<FeatureId, Eigen::Vector2d> before;
  for (const FeatureObservation& f : previous) before.emplace(f.id, f.pixel);
  std::vector<double> distances;
  for (const FeatureObservation& f : current) {
    const auto it = before.find(f.id);
    if (it != before.end()) distances.push_back((f.pixel - it->second).norm());
  }
  if (distances.empty() || static_cast<int>(distances.size()) < min_common) return std::nullopt;
  const auto middle = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
  std::nth_element(distances.begin(), middle, distances.end());
  return *middle;
}

}  // namespace vio::msckf
