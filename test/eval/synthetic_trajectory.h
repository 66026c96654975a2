#pragma once
// Smooth synthetic trajectories with known motion for the evaluation tests.

#include <cmath>

#include <Eigen/Geometry>

#include "vio/core/se3.h"
#include "vio/core/time.h"
#include "vio/io/trajectory.h"

namespace vio::eval::testing {

/// A 3-D Lissajous path with rotation about all axes: no degenerate geometry for any alignment.
inline io::Trajectory MakeLissajousTrajectory(int poses = 600, TimestampNs start_ns = 1'000'000'000,
                                              TimestampNs step_ns = 50'000'000) {
  io::Trajectory trajectory;
  for (int i = 0; i < poses; ++i) {
    const TimestampNs t_ns = start_ns + i * step_ns;
    const double t = NsToSeconds(t_ns - start_ns);
    const Eigen::Vector3d p(3.0 * std::cos(0.3 * t), 2.0 * std::sin(0.5 * t), 1.0 + 0.5 * std::sin(0.7 * t));
    const Eigen::Quaterniond q = Eigen::AngleAxisd(0.4 * t, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.2 * std::sin(t), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(0.1 * std::cos(0.5 * t), Eigen::Vector3d::UnitX());
    trajectory.push_back({t_ns, Pose(q, p)});
  }
  return trajectory;
}

/// Straight flight along world x at `speed` m/s with identity orientation.
inline io::Trajectory MakeStraightTrajectory(int poses, double speed, TimestampNs step_ns = 100'000'000) {
  io::Trajectory trajectory;
  for (int i = 0; i < poses; ++i) {
    const TimestampNs t_ns = i * step_ns;
    trajectory.push_back(
        {t_ns, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(speed * NsToSeconds(t_ns), 0.0, 0.0))});
  }
  return trajectory;
}

}  // namespace vio::eval::testing
