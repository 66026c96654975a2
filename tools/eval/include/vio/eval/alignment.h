#pragma once
// Aligning an estimated trajectory to ground truth, to remove the gauge freedom of odometry
// (world position and yaw; also roll/pitch and scale for vision-only methods).

#include <string>

#include "vio/core/se3.h"
#include "vio/core/status.h"
#include "vio/eval/association.h"
#include "vio/io/trajectory.h"

namespace vio::eval {

enum class AlignmentMode {
  kNone,    ///< Identity.
  kSe3,     ///< Rotation and translation (Umeyama without scale).
  kSim3,    ///< Rotation, translation and scale (Umeyama).
  kPosYaw,  ///< Translation and rotation about the world z axis (gravity) only: VIO's 4 unobservable DoF.
};

/// "none", "se3", "sim3", "posyaw".
std::string AlignmentModeName(AlignmentMode mode);
StatusOr<AlignmentMode> ParseAlignmentMode(const std::string& name);

/// Maps the estimate's world frame e into the ground truth's world frame g:
///   p_g = scale * R_g_e * p_e + p_g_e,   R_g_b = R_g_e * R_e_b.
struct Similarity {
  Pose T_g_e;
  double scale = 1.0;

  /// A pose T_e_b of the estimate, expressed in g.
  io::StampedPose Apply(const io::StampedPose& pose_in_e) const;
  io::Trajectory Apply(const io::Trajectory& trajectory_in_e) const;
};

/// Least-squares fit of the estimated positions onto the ground-truth positions of the pairs,
/// every pair weighted equally (orientations are not used, as in evo and rpg_trajectory_evaluation).
/// se3/sim3 follow Umeyama (1991) and need 3 pairs not all on one line; posyaw has a closed-form yaw
/// and needs horizontal spread. Degenerate input gives an error rather than an arbitrary rotation.
StatusOr<Similarity> AlignTrajectories(const MatchedTrajectories& matched, AlignmentMode mode);

}  // namespace vio::eval
