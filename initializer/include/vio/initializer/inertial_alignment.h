#pragma once
// Stages 2 and 3: metric scale, gravity, extrinsic translation and accelerometer bias from
// up-to-scale camera positions and IMU preintegration, given stage 1's R_b_c, td and bg.
//
// The IMU is preintegrated at the time-offset-compensated stamps t_k + td, so the camera poses need
// no interpolation. With R_k = R_c0_ck R_c_b and the body position p_k = s pbar_k - R_k p_b_c
// (pbar: SfM camera position in c0), eliminating the velocities over keyframe triplets 1, 2, 3
// (Huang, Liu & Wan eq. 26-28, in this project's frames) gives three equations per triplet
//   s [(pbar3 - pbar2) dt12 - (pbar2 - pbar1) dt23] - [(R3 - R2) dt12 - (R2 - R1) dt23] p_b_c
//     - 1/2 (dt12^2 dt23 + dt12 dt23^2) g_c0 = R1 (dv12 dt12 dt23 - dp12 dt23) + R2 dp23 dt12.
// Stage 2 solves for [s, g_c0, p_b_c] (7 unknowns, >= 5 keyframes). Stage 3 imposes |g| with a
// 2-DoF perturbation g = R_c0_e Exp([dth_x, dth_y, 0]) [0, 0, -G] (eq. 29-32) and adds ba through the
// preintegration Jacobians: [s, dth_xy, ba, p_b_c] (9 unknowns), re-linearized a few times.
// Both are weighted least squares (triplet covariance from the preintegration and the SfM noise)
// with Huber re-weighting, solved by SVD; the covariance gives Yang & Shen's termination criterion.

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/preintegration.h"
#include "vio/initializer/options.h"
#include "vio/initializer/types.h"

namespace vio {

struct InertialAlignmentInput {
  const std::vector<CameraKeyframe>* keyframes = nullptr;
  /// keyframes->size() - 1 preintegrations at stamps t_k + td and bias bg (ba linearization 0).
  const std::vector<ImuPreintegration>* preintegrations = nullptr;
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();
  /// Known translation (ExtrinsicMode::kKnown): p_b_c is removed from the unknowns.
  std::optional<Eigen::Vector3d> known_p_b_c;
  /// Gravity direction prior in c0 (unit vector, e.g. from a static start) and its standard
  /// deviation in radians; it enters both stages as extra rows.
  std::optional<Eigen::Vector3d> gravity_direction_prior_c0;
  double gravity_prior_sigma_rad = 0.05;
};

struct InertialAlignmentResult {
  InitFailure failure = InitFailure::kNone;
  std::string message;
  double scale = 0.0;                               ///< metres per SfM unit
  Eigen::Vector3d g_c0 = Eigen::Vector3d::Zero();   ///< m/s^2, in c0
  Eigen::Vector3d p_b_c = Eigen::Vector3d::Zero();  ///< m, camera origin in b
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();     ///< m/s^2 (stage 3 only)
  /// Stage 2: |g| before imposing the magnitude.
  double gravity_magnitude_unconstrained = 0.0;
  /// Covariances, scaled by the a-posteriori variance factor chi2 / dof.
  double scale_variance = 0.0;
  Eigen::Matrix3d p_b_c_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix2d gravity_covariance = Eigen::Matrix2d::Zero();  ///< Stage 3 dth_xy, rad^2.
  Eigen::Matrix3d ba_covariance = Eigen::Matrix3d::Zero();
  int num_triplets = 0;
  int num_downweighted = 0;
};

/// Stage 2 (Huang et al. eq. 27-28).
InertialAlignmentResult SolveScaleGravityTranslation(const InertialAlignmentInput& input,
                                                     const InertialAlignmentOptions& options);

/// Stage 3 (eq. 29-32), starting from stage 2's gravity.
InertialAlignmentResult RefineScaleGravityTranslation(const InertialAlignmentInput& input,
                                                      const InertialAlignmentResult& stage2,
                                                      const InertialAlignmentOptions& options);

/// Body velocities in c0 (m/s) at every keyframe from the refined estimate.
std::vector<Eigen::Vector3d> RecoverVelocities(const InertialAlignmentInput& input,
                                               const InertialAlignmentResult& estimate);

/// Rotation of c0 into a gravity-aligned world: R_w_c0 g_c0 is along -z; the yaw puts the body x
/// axis of the first keyframe (R_c0_b0) in the world x-z plane.
Eigen::Quaterniond GravityAlignedRotation(const Eigen::Vector3d& g_c0, const Eigen::Matrix3d& R_c0_b0);

}  // namespace vio
