#pragma once
// Random states and preintegrations for the backend factor tests (fixed seeds by the caller).

#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/backend/parameter_blocks.h"
#include "vio/core/imu.h"
#include "vio/core/preintegration.h"
#include "vio/core/se3.h"
#include "vio/core/so3.h"

namespace vio::test {

inline Eigen::Vector3d RandomVector(std::mt19937& rng, double sigma) {
  std::normal_distribution<double> normal(0.0, sigma);
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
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

}  // namespace vio::test
