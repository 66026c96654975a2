#pragma once
// Our estimate as MAVLink 2 ODOMETRY (message 331) for an autopilot's external-vision input.
//
// The frame change, in this one place:
//   * world: ours is w, z up (gravity -z), its x and y wherever the initializer put them, taken as
//     East (x) and North (y). MAVLink's MAV_FRAME_LOCAL_NED: north = y_w, east = x_w, down = -z_w,
//     i.e. R_ned_w = [0 1 0; 1 0 0; 0 0 -1]. The yaw of the NED frame is therefore arbitrary (VIO
//     does not see north): PX4 and ArduPilot take external vision as a local frame and align it.
//   * body: ours is the IMU frame b, taken FLU-like (x forward, y left, z up); MAVLink's
//     MAV_FRAME_BODY_FRD (x forward, y right, z down): R_b_frd = diag(1, -1, -1). An IMU mounted
//     otherwise needs its own R_b_frd (OdometryFrames::R_b_frd).
//   * pose: q_ned_frd = R_ned_w * R_w_b * R_b_frd, p_ned = R_ned_w * p_w_b; velocity in body FRD
//     (child_frame_id MAV_FRAME_BODY_FRD): v_frd = R_ned_frd^T * R_ned_w * v_w_b.
// Angular rates are sent as NaN (unknown): the autopilots take attitude from the pose.
// Encoding by the C headers that pymavlink's mavgen generates for the common dialect (build tree).

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/se3.h"

namespace vio::mavlink {

struct OdometryFrames {
  /// Our world w in local NED.
  Eigen::Matrix3d R_ned_w = (Eigen::Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished();
  /// The body FRD frame in our IMU frame b.
  Eigen::Matrix3d R_b_frd = Eigen::Vector3d(1, -1, -1).asDiagonal();
};

/// A state in MAVLink's frames.
struct NedOdometry {
  Eigen::Vector3d p_ned = Eigen::Vector3d::Zero();                ///< m, origin of the body in NED
  Eigen::Quaterniond q_ned_frd = Eigen::Quaterniond::Identity();  ///< body FRD -> NED
  Eigen::Vector3d v_frd = Eigen::Vector3d::Zero();                ///< m/s, in body FRD
};

/// The frame change above.
NedOdometry ToNed(const Pose& T_w_b, const Eigen::Vector3d& v_w_b, const OdometryFrames& frames = OdometryFrames());

/// Our pose covariance (vio::PoseCovariance: [dtheta, dp], the rotation error in the body frame b,
/// the position error in w) as MAVLink's [x, y, z, roll, pitch, yaw]: reordered, the position block
/// rotated into NED, the rotation block into body FRD (small angles about the body's axes: the roll,
/// pitch and yaw errors of a near-level vehicle).
Eigen::Matrix<double, 6, 6> CovarianceToNed(const Eigen::Matrix<double, 6, 6>& cov_w,
                                            const OdometryFrames& frames = OdometryFrames());

/// One ODOMETRY message's content.
struct OdometryMessage {
  uint64_t time_usec = 0;  ///< the state's IMU time
  NedOdometry odometry;
  /// [x, y, z, roll, pitch, yaw] in NED; unset: sent as unknown (NaN first element).
  std::optional<Eigen::Matrix<double, 6, 6>> pose_covariance;
  uint8_t reset_counter = 0;
  int8_t quality = 0;  ///< -1 failed, 0 unknown, 1..100
};

/// Builds MAVLink 2 frames of ODOMETRY (frame_id MAV_FRAME_LOCAL_NED, child_frame_id
/// MAV_FRAME_BODY_FRD, estimator_type MAV_ESTIMATOR_TYPE_VIO) with its own sequence counter.
class OdometryEncoder {
 public:
  OdometryEncoder(uint8_t system_id, uint8_t component_id);
  ~OdometryEncoder();
  OdometryEncoder(const OdometryEncoder&) = delete;
  OdometryEncoder& operator=(const OdometryEncoder&) = delete;

  /// The bytes of one MAVLink 2 frame (header, payload, checksum).
  std::vector<uint8_t> Encode(const OdometryMessage& message);

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace vio::mavlink
