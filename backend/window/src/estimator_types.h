#pragma once
// Internal: the sliding-window estimator's states, landmarks and the geometry shared by
// triangulation, re-anchoring and the reprojection factors.

#include <map>
#include <memory>
#include <optional>
#include <vector>

#include <ceres/manifold.h>
#include <Eigen/Core>

#include "vio/backend/options.h"
#include "vio/backend/parameter_blocks.h"
#include "vio/core/preintegration.h"
#include "vio/core/se3.h"
#include "vio/core/tracked_frame.h"

namespace vio::estimator_internal {

/// One state of the window. Held by unique_ptr so that its parameter blocks keep their addresses
/// (priors and Ceres problems point at them) while the window changes.
struct FrameState {
  double t_cam = 0.0;                  ///< s, camera clock
  double td_ref = 0.0;                 ///< s, the td estimate when the frame entered: the state is at t_cam + td_ref
  PoseBlock pose = PoseBlock::Zero();  ///< T_w_b
  SpeedBiasBlock speed_bias = SpeedBiasBlock::Zero();  ///< [v_w_b, bg, ba]
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();      ///< measured angular rate at t_imu() (rad/s, raw)
  /// From the previous state to this one; null for the oldest state.
  std::shared_ptr<ImuPreintegration> preintegration;
  int num_features = 0;  ///< in the TrackedFrame

  double t_imu() const { return t_cam + td_ref; }
  Pose T_w_b() const { return FromPoseBlock(pose.data()); }
  Eigen::Vector3d v_w_b() const { return speed_bias.head<3>(); }
  Eigen::Vector3d bg() const { return speed_bias.segment<3>(3); }
  Eigen::Vector3d ba() const { return speed_bias.tail<3>(); }
  NavState nav_state() const;
};

struct Observation {
  FrameState* frame = nullptr;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();        ///< normalized image plane, undistorted
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< normalized-plane units / s
  /// False for a feature's first frame (the tracker has no velocity yet); the estimator then
  /// takes the velocity of the next observation.
  bool has_velocity = false;
};

/// A landmark as an inverse depth along its host observation (observations[0]).
struct Landmark {
  std::vector<Observation> observations;  ///< in window order
  double inverse_depth = 0.0;             ///< the parameter block (1/m); valid when triangulated
  bool triangulated = false;

  FrameState* host() const { return observations.front().frame; }
  bool ObservedIn(const FrameState* frame) const;
  /// Removes the observation in `frame`; returns whether there was one.
  bool Erase(const FrameState* frame);
};

/// std::map nodes keep their addresses: the inverse-depth blocks live in them.
using LandmarkMap = std::map<FeatureId, Landmark>;

/// The camera pose and bearing of an observation as the reprojection model sees it: the 3D point
/// at depth z along the ray is T_w_c * (bearing * z), bearing.z() == 1.
struct Ray {
  Pose T_w_c;
  Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();
};
Ray ObservationRay(const Observation& obs, const Pose& T_b_c, double td, ReprojectionModel model);

/// World point of a triangulated landmark.
Eigen::Vector3d LandmarkPointW(const Landmark& landmark, const Pose& T_b_c, double td, ReprojectionModel model);

struct TriangulationLimits {
  double min_angle_rad = 0.0;
  double min_depth_m = 0.0;
  double max_depth_m = 0.0;
};
/// Multi-view linear triangulation (DLT) in the host camera: the host depth, or nothing when the
/// rays are too parallel or the point is not in front of every camera within the depth limits.
std::optional<double> TriangulateHostDepth(const Landmark& landmark, const Pose& T_b_c, double td,
                                           ReprojectionModel model, const TriangulationLimits& limits);

/// Mean image motion (normalized-plane units) of the features seen in both frames and their count.
struct Parallax {
  double mean = 0.0;
  int common = 0;
};
Parallax FrameParallax(const LandmarkMap& landmarks, const FrameState* a, const FrameState* b);

/// Pose block manifold of the window's oldest state during a solve: only its tilt is free.
///   Plus(x, [a, b]) = [p, Exp([a, b, 0]) * q]   (rotation perturbed in the world frame)
///   Minus(y, x)     = the x, y components of Log(q_y * q_x^-1)
/// Position and yaw about the world z axis (gravity) are the 4 directions no measurement of the
/// window observes; with them free, every solve moves the whole window along them by an amount set
/// only by the solver's damping, and those moves accumulate into the trajectory as yaw and position
/// drift. A tilt step changes the yaw only at second order (|delta|^2 / 2).
class GaugeFixedPoseManifold final : public ceres::Manifold {
 public:
  static constexpr int kTangentSize = 2;

  int AmbientSize() const override { return kPoseBlockSize; }
  int TangentSize() const override { return kTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  /// 7x2, row-major.
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  /// 2x7, row-major.
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace vio::estimator_internal
