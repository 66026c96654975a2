#include "vio/mavlink/odometry.h"

#include <cmath>
#include <limits>

// pymavlink's generated C library (build tree); only this file sees it.
#include "common/mavlink.h"

namespace vio::mavlink {
namespace {

constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();

/// MAVLink's upper-right triangle, row-major (21 values); NaN first when unknown.
void UpperTriangle(const std::optional<Eigen::Matrix<double, 6, 6>>& cov, float out[21]) {
  for (int i = 0; i < 21; ++i) out[i] = 0.0f;
  if (!cov) {
    out[0] = kUnknown;
    return;
  }
  int k = 0;
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) out[k++] = static_cast<float>((*cov)(r, c));
  }
}

}  // namespace

NedOdometry ToNed(const Pose& T_w_b, const Eigen::Vector3d& v_w_b, const OdometryFrames& frames) {
  NedOdometry out;
  const Eigen::Matrix3d R_ned_frd = frames.R_ned_w * T_w_b.q().toRotationMatrix() * frames.R_b_frd;
  out.q_ned_frd = Eigen::Quaterniond(R_ned_frd).normalized();
  out.p_ned = frames.R_ned_w * T_w_b.p();
  out.v_frd = R_ned_frd.transpose() * (frames.R_ned_w * v_w_b);
  return out;
}

Eigen::Matrix<double, 6, 6> CovarianceToNed(const Eigen::Matrix<double, 6, 6>& cov_w, const OdometryFrames& frames) {
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.topRightCorner<3, 3>() = frames.R_ned_w;                // position from our dp
  J.bottomLeftCorner<3, 3>() = frames.R_b_frd.transpose();  // rotation from our dtheta (body frame)
  return J * cov_w * J.transpose();
}

struct OdometryEncoder::Impl {
  uint8_t system_id;
  uint8_t component_id;
  mavlink_status_t status{};  // this encoder's sequence number, not the library's channel table
};

OdometryEncoder::OdometryEncoder(uint8_t system_id, uint8_t component_id) : impl_(new Impl{system_id, component_id}) {}
OdometryEncoder::~OdometryEncoder() { delete impl_; }

std::vector<uint8_t> OdometryEncoder::Encode(const OdometryMessage& message) {
  mavlink_odometry_t odometry{};
  const NedOdometry& o = message.odometry;
  odometry.time_usec = message.time_usec;
  odometry.frame_id = MAV_FRAME_LOCAL_NED;
  odometry.child_frame_id = MAV_FRAME_BODY_FRD;
  odometry.x = static_cast<float>(o.p_ned.x());
  odometry.y = static_cast<float>(o.p_ned.y());
  odometry.z = static_cast<float>(o.p_ned.z());
  odometry.q[0] = static_cast<float>(o.q_ned_frd.w());
  odometry.q[1] = static_cast<float>(o.q_ned_frd.x());
  odometry.q[2] = static_cast<float>(o.q_ned_frd.y());
  odometry.q[3] = static_cast<float>(o.q_ned_frd.z());
  odometry.vx = static_cast<float>(o.v_frd.x());
  odometry.vy = static_cast<float>(o.v_frd.y());
  odometry.vz = static_cast<float>(o.v_frd.z());
  odometry.rollspeed = kUnknown;
  odometry.pitchspeed = kUnknown;
  odometry.yawspeed = kUnknown;
  UpperTriangle(message.pose_covariance, odometry.pose_covariance);
  UpperTriangle(std::nullopt, odometry.velocity_covariance);
  odometry.reset_counter = message.reset_counter;
  odometry.estimator_type = MAV_ESTIMATOR_TYPE_VIO;
  odometry.quality = message.quality;

  mavlink_message_t msg{};
  mavlink_msg_odometry_encode_status(impl_->system_id, impl_->component_id, &impl_->status, &msg, &odometry);
  std::vector<uint8_t> bytes(MAVLINK_MAX_PACKET_LEN);
  bytes.resize(mavlink_msg_to_send_buffer(bytes.data(), &msg));
  return bytes;
}

}  // namespace vio::mavlink
