#pragma once
// Types shared by the initializer stages.
//
// Frames: c0 is the camera frame of the first keyframe of the window (the SfM reference); w is a
// gravity-aligned world (z up, gravity [0, 0, -g]) whose yaw puts the first keyframe's body x axis
// in the x-z plane; b is the IMU body frame and c the camera frame.
// Time: keyframes carry camera-clock stamps; the IMU time of a stamp is t_cam + td (vio/core/time.h).

#include <string>

#include <Eigen/Core>

#include "vio/core/se3.h"
#include "vio/core/status.h"

namespace vio {

/// Why an initialization attempt did not (yet) succeed.
enum class InitFailure {
  kNone,
  kTooFewKeyframes,              ///< Window holds fewer keyframes than required.
  kNotEnoughParallax,            ///< No keyframe pair with the parallax the five-point step needs.
  kSfmFailed,                    ///< Five-point, PnP or bundle adjustment failed.
  kNotEnoughImu,                 ///< IMU data does not cover the keyframes at the current time offset.
  kNotEnoughRotation,            ///< Rotation excitation below the threshold (Yang & Shen V-A.2).
  kTimeOffsetNotConverged,       ///< Time-offset compensation did not settle.
  kTimeOffsetImplausible,        ///< |td| beyond the configured bound.
  kGyroBiasImplausible,          ///< |bg| beyond the configured bound.
  kRotationAlignmentFailed,      ///< The nonlinear rotation alignment did not converge.
  kScaleNotPositive,             ///< Stage 2 or 3 gave a non-positive metric scale.
  kGravityMagnitudeImplausible,  ///< Stage 2 gravity far from the configured magnitude.
  kAccelBiasImplausible,         ///< |ba| beyond the configured bound.
  kTranslationNotConverged,      ///< Extrinsic translation or scale still too uncertain (Yang & Shen V-B.5).
  kGravityNotConverged,          ///< Gravity direction still too uncertain (InertialAlignmentOptions).
  kNotConverged,                 ///< Successive attempts still disagree.
  kTimedOut,                     ///< No success within ConvergenceOptions::max_data_time_s.
};

/// snake_case name written in logs and benchmark rows, e.g. "not_enough_rotation".
std::string ToString(InitFailure failure);

/// A keyframe's camera pose from the vision-only SfM: T_c0_c, translation up to the SfM scale.
struct CameraKeyframe {
  double t_cam = 0.0;  ///< Camera-clock stamp (s).
  Pose T_c0_c;
};

/// Wall-clock compute time of one attempt, per stage (milliseconds).
struct StageTimes {
  double sfm_ms = 0.0;
  double gyro_ms = 0.0;    ///< Stage 1 (linear rotation + nonlinear alignment + compensation).
  double joint_ms = 0.0;   ///< Joint visual-gyroscope bundle adjustment and stage 1 on its poses.
  double linear_ms = 0.0;  ///< Stage 2.
  double refine_ms = 0.0;  ///< Stage 3, velocities and hand-off.
  double total_ms = 0.0;
};

}  // namespace vio
