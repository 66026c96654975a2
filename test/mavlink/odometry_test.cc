// The frame change to MAVLink (vio/mavlink/odometry.h) on known poses, and the ODOMETRY frame's
// header bytes from the generated encoder.

#include <cmath>

#include <gtest/gtest.h>

#include "vio/mavlink/odometry.h"

namespace vio::mavlink {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// Yaw, pitch, roll (Z-Y-X, aerospace) of a NED <- FRD rotation, in degrees.
Eigen::Vector3d YawPitchRollDeg(const Eigen::Quaterniond& q_ned_frd) {
  const Eigen::Matrix3d R = q_ned_frd.toRotationMatrix();
  const double pitch = std::asin(-R(2, 0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Eigen::Vector3d(yaw, pitch, roll) / kDeg;
}

/// Our IMU frame (FLU) yawed by `yaw` about world z (up) and then pitched nose up by `pitch`.
Pose Attitude(double yaw_deg, double pitch_nose_up_deg, const Eigen::Vector3d& p = Eigen::Vector3d::Zero()) {
  // In FLU, nose up is a negative rotation about y (left).
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ())) *
      Eigen::Quaterniond(Eigen::AngleAxisd(-pitch_nose_up_deg * kDeg, Eigen::Vector3d::UnitY()));
  return Pose(q, p);
}

TEST(OdometryFramesTest, LevelFacingWorldXIsHeadingEast) {
  // World x is East: a level body looking along it has yaw +90 deg in NED.
  const NedOdometry o = ToNed(Attitude(0, 0), Eigen::Vector3d(1, 0, 0));
  const Eigen::Vector3d ypr = YawPitchRollDeg(o.q_ned_frd);
  EXPECT_NEAR(ypr.x(), 90.0, 1e-9);
  EXPECT_NEAR(ypr.y(), 0.0, 1e-9);
  EXPECT_NEAR(ypr.z(), 0.0, 1e-9);
  // Moving along its nose: forward in FRD.
  EXPECT_TRUE(o.v_frd.isApprox(Eigen::Vector3d(1, 0, 0), 1e-12)) << o.v_frd.transpose();
}

TEST(OdometryFramesTest, YawedNinetyDegreesFacesNorth) {
  // World y is North: yawed +90 deg about up, the body faces North, the NED identity.
  const NedOdometry o = ToNed(Attitude(90, 0, Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(0, 1, 0.5));
  EXPECT_NEAR(o.q_ned_frd.angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-9);
  // Position: north = y, east = x, down = -z.
  EXPECT_TRUE(o.p_ned.isApprox(Eigen::Vector3d(2, 1, -3), 1e-12)) << o.p_ned.transpose();
  // 1 m/s forward, 0.5 m/s up: FRD (1, 0, -0.5).
  EXPECT_TRUE(o.v_frd.isApprox(Eigen::Vector3d(1, 0, -0.5), 1e-12)) << o.v_frd.transpose();
}

TEST(OdometryFramesTest, PitchedUpIsPositivePitch) {
  const NedOdometry o = ToNed(Attitude(90, 20), Eigen::Vector3d::Zero());
  const Eigen::Vector3d ypr = YawPitchRollDeg(o.q_ned_frd);
  EXPECT_NEAR(ypr.x(), 0.0, 1e-9);
  EXPECT_NEAR(ypr.y(), 20.0, 1e-9);
  EXPECT_NEAR(ypr.z(), 0.0, 1e-9);
  // The body's z (FRD down) in NED: it tilts toward North (the nose's heading) when the nose is up.
  const Eigen::Vector3d down_body_in_ned = o.q_ned_frd * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(down_body_in_ned.x(), std::sin(20 * kDeg), 1e-9);
  EXPECT_NEAR(down_body_in_ned.z(), std::cos(20 * kDeg), 1e-9);
}

TEST(OdometryFramesTest, RolledRightIsPositiveRoll) {
  // FLU: right wing down is a positive rotation about x (forward).
  const Pose T_w_b(Attitude(90, 0).q() * Eigen::Quaterniond(Eigen::AngleAxisd(15 * kDeg, Eigen::Vector3d::UnitX())),
                   Eigen::Vector3d::Zero());
  const Eigen::Vector3d ypr = YawPitchRollDeg(ToNed(T_w_b, Eigen::Vector3d::Zero()).q_ned_frd);
  EXPECT_NEAR(ypr.x(), 0.0, 1e-9);
  EXPECT_NEAR(ypr.y(), 0.0, 1e-9);
  EXPECT_NEAR(ypr.z(), 15.0, 1e-9);
}

TEST(OdometryFramesTest, CovarianceIsReorderedAndRotated) {
  // Ours: [dtheta in b, dp in w]. Theirs: [x(N), y(E), z(D), roll, pitch, yaw] (rotation in FRD).
  Eigen::Matrix<double, 6, 6> ours = Eigen::Matrix<double, 6, 6>::Zero();
  ours.diagonal() << 1, 2, 3, 10, 20, 30;
  const Eigen::Matrix<double, 6, 6> ned = CovarianceToNed(ours);
  Eigen::Matrix<double, 6, 1> expected;
  expected << 20, 10, 30, 1, 2, 3;
  EXPECT_TRUE(ned.diagonal().isApprox(expected, 1e-12)) << ned.diagonal().transpose();
}

TEST(OdometryEncoderTest, WritesMavlink2OdometryFrames) {
  OdometryEncoder encoder(1, 197);
  OdometryMessage message;
  message.time_usec = 123456789;
  const std::vector<uint8_t> first = encoder.Encode(message);
  const std::vector<uint8_t> second = encoder.Encode(message);
  ASSERT_GE(first.size(), 12u);
  EXPECT_EQ(first[0], 0xFD) << "MAVLink 2 start byte";
  EXPECT_EQ(static_cast<size_t>(first[1]) + 12u, first.size()) << "header 10 + payload + checksum 2";
  EXPECT_EQ(first[5], 1);    // system id
  EXPECT_EQ(first[6], 197);  // component id
  EXPECT_EQ(first[7] | (first[8] << 8) | (first[9] << 16), 331);
  EXPECT_EQ(static_cast<uint8_t>(second[4] - first[4]), 1) << "the sequence number counts up";
}

}  // namespace
}  // namespace vio::mavlink
