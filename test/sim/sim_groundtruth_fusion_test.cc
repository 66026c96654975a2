// FuseGroundtruthWithImu: a motion with more in it than its 20 Hz samples show (a 3 Hz wiggle on a
// slow sweep), sampled as a groundtruth, and its ideal 200 Hz IMU. The fusion must recover the motion
// between the samples, which a spline through the samples alone cannot, and pass through the samples.

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "vio/core/so3.h"
#include "vio/sim/groundtruth_fusion.h"
#include "vio/sim/trajectory.h"

namespace vio::sim {
namespace {

constexpr TimestampNs kOriginNs = 1'000'000'000'000;
constexpr double kRadToDeg = 180.0 / M_PI;

std::unique_ptr<Trajectory> WiggleMotion() {
  RichRotationTrajectoryOptions o;
  o.amplitude_m = Eigen::Vector3d(0.06, 0.05, 0.03);
  o.period_s = Eigen::Vector3d(0.33, 0.41, 0.29);
  o.angle_amplitude_rad = Eigen::Vector3d(0.05, 0.04, 0.1);
  o.angle_period_s = Eigen::Vector3d(0.37, 0.31, 0.45);
  o.duration_s = 6.0;
  return MakeRichRotationTrajectory(o).value();
}

io::Trajectory Sampled(const Trajectory& motion, double rate_hz, double delay_s) {
  io::Trajectory poses;
  for (double t = motion.t_begin(); t <= motion.t_end(); t += 1.0 / rate_hz) {
    poses.push_back({kOriginNs + SecondsToNs(t + delay_s), motion.T_w_b(t)});
  }
  return poses;
}

RecordedImu IdealImu(const Trajectory& motion) {
  RecordedImu imu;
  for (double t = motion.t_begin(); t <= motion.t_end(); t += 0.005) {
    const ImuSample s = motion.IdealImu(t);
    imu.records.push_back({kOriginNs + SecondsToNs(t), s.gyro, s.accel});
  }
  return imu;
}

struct Errors {
  double position_m = 0.0;
  double rotation_deg = 0.0;
};

/// Largest error over the IMU stamps of `poses` (on the groundtruth clock, delay_s late).
Errors MaxErrors(const Trajectory& motion, const io::Trajectory& poses, double delay_s) {
  Errors e;
  for (const io::StampedPose& p : poses) {
    const Pose truth = motion.T_w_b(NsToSeconds(p.t_ns - kOriginNs) - delay_s);
    e.position_m = std::max(e.position_m, (p.T_w_b.p() - truth.p()).norm());
    e.rotation_deg = std::max(e.rotation_deg, so3::Log(truth.q().conjugate() * p.T_w_b.q()).norm() * kRadToDeg);
  }
  return e;
}

TEST(SimGroundtruthFusionTest, RecoversTheMotionBetweenTheSamples) {
  const std::unique_ptr<Trajectory> motion = WiggleMotion();
  constexpr double kDelay = 1e-3;  // groundtruth stamps 1 ms late, as on EuRoC
  const io::Trajectory groundtruth = Sampled(*motion, 20.0, kDelay);
  const RecordedImu imu = IdealImu(*motion);
  const StatusOr<io::Trajectory> fused = FuseGroundtruthWithImu(groundtruth, imu, kDelay, {});
  ASSERT_TRUE(fused.ok()) << fused.status().message();
  ASSERT_GT(fused->size(), 1000u);
  EXPECT_EQ(fused->front().t_ns, groundtruth.front().t_ns);  // the first sample, on the groundtruth's clock
  const Errors fusion = MaxErrors(*motion, *fused, kDelay);

  // The groundtruth's own spline at its interval, read at the same stamps.
  SplineFitOptions spline;
  spline.knot_spacing_s = 0.05;
  TimestampNs origin_ns = 0;
  const std::unique_ptr<Trajectory> splined = FitSplineTrajectory(groundtruth, spline, &origin_ns).value();
  io::Trajectory spline_poses;
  for (const io::StampedPose& p : *fused) {
    const double t = NsToSeconds(p.t_ns - origin_ns);
    if (t >= splined->t_begin() && t <= splined->t_end()) spline_poses.push_back({p.t_ns, splined->T_w_b(t)});
  }
  const Errors spline_only = MaxErrors(*motion, spline_poses, kDelay);

  EXPECT_LT(fusion.position_m, 2e-4);
  EXPECT_LT(fusion.rotation_deg, 0.01);
  EXPECT_GT(spline_only.position_m, 10.0 * fusion.position_m);
  EXPECT_GT(spline_only.rotation_deg, 10.0 * fusion.rotation_deg);
}

TEST(SimGroundtruthFusionTest, LowFrequencyAccelerometerErrorsStayOut) {
  // A bias the groundtruth does not know: 0.1 m/s^2 on every axis. Pinned every 50 ms, the
  // positions move by 0.03-0.25 mm (b h^2 / 8 = 0.03 mm with hard pins).
  const std::unique_ptr<Trajectory> motion = WiggleMotion();
  const io::Trajectory groundtruth = Sampled(*motion, 20.0, 0.0);
  RecordedImu imu = IdealImu(*motion);
  for (io::ImuRecord& r : imu.records) r.accel += Eigen::Vector3d::Constant(0.1);
  const StatusOr<io::Trajectory> fused = FuseGroundtruthWithImu(groundtruth, imu, 0.0, {});
  ASSERT_TRUE(fused.ok()) << fused.status().message();
  // Inside the first and the last groundtruth interval, with one pin on one side, up to 1 mm.
  const io::Trajectory inner(fused->begin() + 10, fused->end() - 10);
  EXPECT_LT(MaxErrors(*motion, inner, 0.0).position_m, 3e-4);
  EXPECT_LT(MaxErrors(*motion, *fused, 0.0).position_m, 1e-3);
}

TEST(SimGroundtruthFusionTest, BadInputIsAClearError) {
  const std::unique_ptr<Trajectory> motion = WiggleMotion();
  const io::Trajectory groundtruth = Sampled(*motion, 20.0, 0.0);
  RecordedImu far = IdealImu(*motion);
  for (io::ImuRecord& r : far.records) r.t_ns += SecondsToNs(100.0);
  const StatusOr<io::Trajectory> disjoint = FuseGroundtruthWithImu(groundtruth, far, 0.0, {});
  ASSERT_FALSE(disjoint.ok());
  EXPECT_NE(disjoint.status().message().find("within the groundtruth's span"), std::string::npos);
  GroundtruthFusionOptions bad;
  bad.accel_sigma = 0.0;
  const StatusOr<io::Trajectory> refused = FuseGroundtruthWithImu(groundtruth, IdealImu(*motion), 0.0, bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("accel_sigma"), std::string::npos);
}

}  // namespace
}  // namespace vio::sim
