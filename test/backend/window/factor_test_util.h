#pragma once
// Random states and preintegrations for the backend factor tests (fixed seeds by the caller).

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/backend/parameter_blocks.h"
#include "vio/backend/reprojection_factor_imu_interp.h"
#include "vio/core/draw_vector.h"
#include "vio/core/imu.h"
#include "vio/core/preintegration.h"
#include "vio/core/se3.h"
#include "vio/core/so3.h"

namespace vio::test {

inline Eigen::Vector3d RandomVector(std::mt19937& rng, double sigma) {
  std::normal_distribution<double> normal(0.0, sigma);
  return vio::DrawVector<3>(normal, rng);
}

inline Pose RandomPose(std::mt19937& rng, double rotation_sigma, double position_sigma) {
  return Pose(so3::ExpQuaternion(RandomVector(rng, rotation_sigma)), RandomVector(rng, position_sigma));
}

/// IMU samples at `rate_hz` over [t0 - margin, t1 + margin] with smoothly varying random rates.
inline std::vector<ImuSample> RandomImuSamples(std::mt19937& rng, double t0, double t1, double rate_hz) {
  const Eigen::Vector3d gyro0 = RandomVector(rng, 0.5), gyro1 = RandomVector(rng, 0.5);
  const Eigen::Vector3d accel0 = Eigen::Vector3d(0.0, 0.0, kGravityMagnitude) + RandomVector(rng, 1.0);
  const Eigen::Vector3d accel1 = RandomVector(rng, 1.0);
  std::vector<ImuSample> samples;
  const double margin = 2.0 / rate_hz;
  for (double t = t0 - margin; t <= t1 + margin; t += 1.0 / rate_hz) {
    ImuSample s;
    s.t = t;
    s.gyro = gyro0 + gyro1 * std::sin(3.0 * t);
    s.accel = accel0 + accel1 * std::cos(2.0 * t);
    samples.push_back(s);
  }
  return samples;
}

inline std::shared_ptr<const ImuPreintegration> RandomPreintegration(std::mt19937& rng, double t0, double t1,
                                                                     const Eigen::Vector3d& bg,
                                                                     const Eigen::Vector3d& ba) {
  auto pre = ImuPreintegration::Create(RandomImuSamples(rng, t0, t1, 200.0), t0, t1, ImuNoise(), bg, ba);
  CHECK(pre.ok()) << pre.status().message();
  return std::make_shared<const ImuPreintegration>(std::move(pre).value());
}

inline SpeedBiasBlock MakeSpeedBias(const Eigen::Vector3d& v, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  SpeedBiasBlock block;
  block << v, bg, ba;
  return block;
}

/// Geometry shared by the reprojection tests: a landmark in front of both cameras.
struct ReprojectionScene {
  PoseBlock host, target, extrinsic;
  double rho = 0.0;  ///< 1/m, along the host bearing [uv_host, 1]
  double td = 0.0;   ///< s
  Eigen::Vector2d uv_host;

  /// The reprojection factors' parameter blocks: host, target, extrinsic, rho, td.
  std::vector<double*> Parameters() { return {host.data(), target.data(), extrinsic.data(), &rho, &td}; }
};

inline ReprojectionScene RandomReprojectionScene(std::mt19937& rng) {
  ReprojectionScene s;
  const Pose T_w_bh = RandomPose(rng, 1.0, 2.0);
  const Pose T_b_c(so3::ExpQuaternion(RandomVector(rng, 0.3)), RandomVector(rng, 0.1));
  // Target camera close to the host camera so that the point stays in front of it.
  const Pose T_ch_ct(so3::ExpQuaternion(RandomVector(rng, 0.1)), RandomVector(rng, 0.2));
  const Pose T_w_bt = T_w_bh * T_b_c * T_ch_ct * T_b_c.Inverse();
  s.host = ToPoseBlock(T_w_bh);
  s.target = ToPoseBlock(T_w_bt);
  s.extrinsic = ToPoseBlock(T_b_c);
  s.uv_host = Eigen::Vector2d(RandomVector(rng, 0.3).head<2>());
  s.rho = 1.0 / (3.0 + 2.0 * std::abs(RandomVector(rng, 1.0).x()));
  s.td = RandomVector(rng, 0.03).x();
  return s;
}

/// An observation at `uv` with random constant body rates and reference offset.
inline InterpolatedObservation RandomInterpolatedObservation(std::mt19937& rng, const Eigen::Vector2d& uv) {
  InterpolatedObservation obs;
  obs.uv = uv;
  obs.angular_rate_b = RandomVector(rng, 1.0);
  obs.velocity_b = RandomVector(rng, 1.0);
  obs.td_ref = RandomVector(rng, 0.03).x();
  return obs;
}

}  // namespace vio::test
