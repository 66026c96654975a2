#pragma once
// Stage 1: camera-IMU rotation, time offset and gyroscope bias from keyframe rotations.
//
// 1. Yang & Shen V-A: the linear quaternion system [Q1(q_bi_bj) - Q2(q_ci_cj)] q_b_c = 0 stacked over
//    keyframe pairs with robust weights; its second-smallest singular value measures rotation
//    excitation (the termination criterion).
// 2. Huang, Liu & Wan eq. 24-25: Ceres minimizes GyroRotationFactor over all consecutive pairs for
//    R_b_c, the time-offset increment and bg; the preintegration is recomputed after each bias update.
// 3. Huang et al. VI-D: while the increment exceeds the compensation threshold, the stamps are
//    shifted by it and the window is re-preintegrated at the shifted stamps. The IMU buffer is kept,
//    so no keyframe is discarded; the final estimate rests on an increment below the threshold,
//    where the camera-motion interpolation is accurate.
// 4. RefineWithVisualGyroscope: a bundle adjustment of the SfM with these rotation residuals, so
//    that the gyroscope fixes what the tracks leave loose (the vision-only rotations drift by
//    0.1-0.5 deg over a window on a mostly planar scene), then step 2 again on its poses.

#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/imu.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/preintegration.h"
#include "vio/core/tracked_frame.h"
#include "vio/initializer/options.h"
#include "vio/initializer/sfm.h"
#include "vio/initializer/types.h"

namespace vio {

/// Preintegrates the IMU between consecutive keyframes over [t_k + td, t_{k+1} + td] at biases
/// (bg, ba). `imu` must cover the first and last shifted stamps.
StatusOr<std::vector<ImuPreintegration>> PreintegrateKeyframes(const std::vector<CameraKeyframe>& keyframes,
                                                               const ImuBuffer& imu, double td, const ImuNoise& noise,
                                                               const Eigen::Vector3d& bg, const Eigen::Vector3d& ba);

/// Camera angular rates (rad/s, in each keyframe's camera frame) by central differences of the
/// keyframe rotations (one-sided at the ends). Needs at least 2 keyframes.
std::vector<Eigen::Vector3d> CameraAngularRates(const std::vector<CameraKeyframe>& keyframes);

struct LinearRotationResult {
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();
  /// Singular values of the weighted stacked system, ascending.
  Eigen::Vector4d singular_values = Eigen::Vector4d::Zero();
  /// Second-smallest singular value (Yang & Shen's sigma_R^min2).
  double excitation = 0.0;
  int num_pairs = 0;
  int num_downweighted = 0;  ///< Pairs whose residual exceeded the robust threshold.
};

/// Solves Yang & Shen eq. 7 from matched relative rotations q_bi_bj (gyro) and q_ci_cj (camera).
/// The weights (eq. 9) come from the residuals of the previous solve, starting from unit weights.
LinearRotationResult SolveExtrinsicRotationLinear(const std::vector<Eigen::Quaterniond>& q_bi_bj,
                                                  const std::vector<Eigen::Quaterniond>& q_ci_cj,
                                                  double robust_threshold_rad, int reweighting_iterations = 3);

/// Starting point and what is held fixed.
struct GyroAlignmentGuess {
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();
  double td = 0.0;                               ///< s
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();  ///< rad/s
  bool estimate_rotation = true;
  bool use_linear_rotation = true;  ///< Replace q_b_c by the linear solution first.
  bool estimate_td = true;
  /// Prior standard deviation on bg around `bg` (rad/s, static start); <= 0: no prior.
  double bg_prior_sigma = 0.0;
};

struct GyroAlignmentResult {
  InitFailure failure = InitFailure::kNone;
  std::string message;  ///< Detail for a failure.
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();
  double td = 0.0;
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  /// Covariance of [R_b_c tangent (rad, right perturbation), td (s), bg (rad/s)], scaled by the
  /// a-posteriori variance factor when that exceeds 1.
  Eigen::Matrix<double, 7, 7> covariance = Eigen::Matrix<double, 7, 7>::Zero();
  LinearRotationResult linear;
  int td_compensations = 0;
  double rms_residual_rad = 0.0;
  /// Keyframes actually used (a trailing or leading keyframe may lack IMU at the shifted stamps).
  int first_keyframe = 0;
  int num_keyframes = 0;
};

/// Runs stage 1 over `keyframes` (camera poses up to scale, consecutive pairs).
GyroAlignmentResult AlignGyroscope(const std::vector<CameraKeyframe>& keyframes, const ImuBuffer& imu,
                                   const ImuNoise& noise, const GyroAlignmentOptions& options,
                                   const GyroAlignmentGuess& guess);

/// Stage 1 refined jointly with the SfM.
struct VisualGyroRefinement {
  bool usable = false;  ///< False: the solver gave no usable solution; keep the inputs.
  /// Same keyframes and SfM unit (reference baseline 1) as the input SfM, T_c0_c.
  std::vector<CameraKeyframe> keyframes;
  std::map<FeatureId, Eigen::Vector3d> points_c0;
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();
  double td = 0.0;                               ///< s
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();  ///< rad/s
  double reprojection_rms_px = 0.0;
  int iterations = 0;
};

/// Joint visual-gyroscope bundle adjustment: the SfM's reprojection errors (Cauchy loss, feature
/// noise from the median SfM residual, at least GyroAlignmentOptions::min_feature_sigma_px) and stage 1's rotation
/// residuals between consecutive keyframes, with the camera poses, points, R_b_c, the time-offset increment and bg free
/// (first camera fixed; held fixed what `guess` holds fixed). The gyroscope's relative rotations are far more precise
/// than a window of tracks on a near-planar scene, where rotation trades against translation; fixing that ambiguity
/// sharpens both the rotations and the positions stage 2 needs. `frames`: the keyframes the SfM ran on; `stage1`:
/// AlignGyroscope's result on `sfm.keyframes`.
VisualGyroRefinement RefineWithVisualGyroscope(const std::vector<TrackedFrame>& frames, const SfmResult& sfm,
                                               const GyroAlignmentResult& stage1, const ImuBuffer& imu,
                                               const ImuNoise& noise, double focal_length_px,
                                               const GyroAlignmentOptions& options, const GyroAlignmentGuess& guess);

}  // namespace vio
