#pragma once
// Continuous-time body trajectories for the simulator. Every trajectory is C2 in position and C1 in
// orientation (angular velocity continuous), so ideal IMU readings come from analytic derivatives.
//
// Time `t` is in seconds on the IMU clock, relative to the simulated sequence's origin
// (SimulatedSequence::time_origin_ns); valid times are [t_begin(), t_end()].
// World z is up, gravity vio::GravityWorld() = [0, 0, -9.81].

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vio/core/imu.h"
#include "vio/core/se3.h"
#include "vio/core/status.h"
#include "vio/io/trajectory.h"

namespace vio::sim {

/// Kinematic state of the body frame b in the world frame w at one instant.
struct TrajectoryState {
  Pose T_w_b;                                         ///< p_w = T_w_b * p_b
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();    ///< m/s, in w
  Eigen::Vector3d a_w_b = Eigen::Vector3d::Zero();    ///< m/s^2, in w (gravity not included)
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();  ///< angular rate of b w.r.t. w, in b, rad/s
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;

  double t_begin() const { return t_begin_; }
  double t_end() const { return t_end_; }
  double duration() const { return t_end_ - t_begin_; }

  /// State at time t (s); t is clamped to [t_begin(), t_end()].
  virtual TrajectoryState Evaluate(double t) const = 0;

  Pose T_w_b(double t) const { return Evaluate(t).T_w_b; }
  /// Noise-free, bias-free IMU reading at t: gyro = omega_b, accel = R_w_b^T (a_w - g_w).
  ImuSample IdealImu(double t) const;

 protected:
  Trajectory(double t_begin, double t_end) : t_begin_(t_begin), t_end_(t_end) {}

 private:
  double t_begin_;
  double t_end_;
};

/// Huang, Liu & Wan's simulation (Sec. VII-B): a circle of 3 m radius with sinusoidal vertical
/// motion, 25.527 m per lap with the defaults. Heading follows the tangent; small roll/pitch
/// oscillations excite rotation about all body axes (needed to observe the extrinsic rotation).
///   p(t) = center + [r cos(th), r sin(th), A sin(k th)],  th = 2 pi laps t / duration
///   yaw = th + pi/2 (tangent), roll = a_r sin(2 pi t / T_r), pitch = a_p sin(2 pi t / T_p)
struct CircleTrajectoryOptions {
  double radius_m = 3.0;
  Eigen::Vector3d center_w = Eigen::Vector3d(0.0, 0.0, 1.5);  ///< m
  /// The paper gives only radius and length: A * k = 4 m makes one lap exactly 25.527 m long.
  double vertical_amplitude_m = 1.0;
  double vertical_cycles = 4.0;  ///< Vertical oscillations per lap.
  double laps = 1.0;
  double duration_s = 20.0;  ///< Time for all laps.
  double roll_amplitude_rad = 0.15;
  double roll_period_s = 3.1;
  double pitch_amplitude_rad = 0.12;
  double pitch_period_s = 4.3;

  Status Validate() const;
};

/// Lissajous position with independent sinusoidal roll, pitch and yaw (Z-Y-X Euler angles):
/// strong rotation about every body axis, for calibration observability tests.
///   p_i(t) = center_i + A_i sin(2 pi t / P_i + phase_i),   angle_i(t) = B_i sin(2 pi t / Q_i + psi_i)
struct RichRotationTrajectoryOptions {
  Eigen::Vector3d center_w = Eigen::Vector3d(0.0, 0.0, 1.5);     ///< m
  Eigen::Vector3d amplitude_m = Eigen::Vector3d(1.5, 1.2, 0.4);  ///< A (x, y, z)
  Eigen::Vector3d period_s = Eigen::Vector3d(7.0, 5.0, 3.0);     ///< P (x, y, z)
  Eigen::Vector3d phase_rad = Eigen::Vector3d(0.0, 0.7, 1.9);    ///< phase (x, y, z)
  /// B for (roll, pitch, yaw)
  Eigen::Vector3d angle_amplitude_rad = Eigen::Vector3d(0.35, 0.3, 0.8);
  Eigen::Vector3d angle_period_s = Eigen::Vector3d(2.3, 2.9, 6.1);   ///< Q for (roll, pitch, yaw)
  Eigen::Vector3d angle_phase_rad = Eigen::Vector3d(0.3, 1.1, 0.0);  ///< psi for (roll, pitch, yaw)
  double duration_s = 30.0;

  Status Validate() const;
};

/// Fit of a uniform cumulative cubic B-spline on SO(3) x R3 (C2 in position and rotation) to poses.
/// Control points sit at knot times t_k = t0 + (k - 1) h; each is the average of the input poses
/// within +-h/2 of t_k (rotations averaged in the tangent space of the nearest pose; poses are
/// linearly / slerp interpolated when the window holds none). The spline's own kernel then smooths
/// further: this removes Vicon jitter so accelerations stay realistic, at the cost of a bias of about
/// h^2/6 * |a| against the input (3 mm at h = 0.1 s, 2 m/s^2). The spline itself is the truth.
struct SplineFitOptions {
  double knot_spacing_s = 0.1;  ///< h
  double start_s = 0.0;         ///< Offset of t = 0 after the first input pose.
  double duration_s = 0.0;      ///< 0: up to the last input pose.

  Status Validate() const;
};

StatusOr<std::unique_ptr<Trajectory>> MakeCircleTrajectory(const CircleTrajectoryOptions& options);
StatusOr<std::unique_ptr<Trajectory>> MakeRichRotationTrajectory(const RichRotationTrajectoryOptions& options);

/// Fits poses (T_w_b, strictly increasing stamps). t = 0 of the result is the input's first stamp
/// plus max(start_s, knot_spacing_s) (the first control point needs data one knot earlier); the
/// result ends 2 knots before the last pose at the latest. `*origin_ns` (optional) receives the
/// instant of t = 0 in the input's clock.
StatusOr<std::unique_ptr<Trajectory>> FitSplineTrajectory(const vio::io::Trajectory& poses,
                                                          const SplineFitOptions& options,
                                                          TimestampNs* origin_ns = nullptr);

/// Reads a TUM or EuRoC groundtruth file (vio::io::ReadTrajectory) and fits it.
StatusOr<std::unique_ptr<Trajectory>> LoadSplineTrajectory(const std::string& path, const SplineFitOptions& options,
                                                           TimestampNs* origin_ns = nullptr);

/// Axis-aligned bounding box of the body positions, sampled every `step_s` seconds.
Eigen::AlignedBox3d PositionBounds(const Trajectory& trajectory, double step_s = 0.05);

}  // namespace vio::sim
