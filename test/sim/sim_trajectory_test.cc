// Trajectories of the simulator: analytic derivatives, spline fit, preintegration consistency.

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vio/core/preintegration.h"
#include "vio/core/so3.h"
#include "vio/sim/simulator.h"
#include "vio/sim/trajectory.h"

namespace vio::sim {
namespace {

std::unique_ptr<Trajectory> Circle() { return MakeCircleTrajectory({}).value(); }
std::unique_ptr<Trajectory> RichRotation() { return MakeRichRotationTrajectory({}).value(); }

/// A spline fitted to the parametric circle sampled at 200 Hz (no data files needed).
std::unique_ptr<Trajectory> SplineOfCircle() {
  const std::unique_ptr<Trajectory> circle = Circle();
  io::Trajectory poses;
  for (int k = 0; k * 0.005 <= circle->t_end(); ++k) {
    poses.push_back({1'000'000'000 + SecondsToNs(k * 0.005), circle->T_w_b(k * 0.005)});
  }
  return FitSplineTrajectory(poses, SplineFitOptions{}).value();
}

/// Central differences of the pose against the analytic velocity, acceleration and body rate.
void ExpectDerivativesMatch(const Trajectory& trajectory, double t) {
  constexpr double kStep = 1e-4;
  const TrajectoryState s = trajectory.Evaluate(t);
  const TrajectoryState sp = trajectory.Evaluate(t + kStep);
  const TrajectoryState sm = trajectory.Evaluate(t - kStep);
  const Eigen::Vector3d v_num = (sp.T_w_b.p() - sm.T_w_b.p()) / (2 * kStep);
  const Eigen::Vector3d a_num = (sp.T_w_b.p() - 2 * s.T_w_b.p() + sm.T_w_b.p()) / (kStep * kStep);
  const Eigen::Vector3d w_num = so3::Log(sm.T_w_b.q().conjugate() * sp.T_w_b.q()) / (2 * kStep);
  EXPECT_LT((v_num - s.v_w_b).norm(), 1e-6 * (1 + s.v_w_b.norm())) << "t = " << t;
  EXPECT_LT((a_num - s.a_w_b).norm(), 1e-3 * (1 + s.a_w_b.norm())) << "t = " << t;
  EXPECT_LT((w_num - s.omega_b).norm(), 1e-6 * (1 + s.omega_b.norm())) << "t = " << t;
}

TEST(SimTrajectoryTest, AnalyticDerivativesMatchFiniteDifferences) {
  for (const auto& trajectory : {Circle(), RichRotation(), SplineOfCircle()}) {
    for (double t = 0.37; t < trajectory->t_end() - 0.1; t += 1.13) ExpectDerivativesMatch(*trajectory, t);
  }
}

TEST(SimTrajectoryTest, HuangCircleHasThePapersLength) {
  const std::unique_ptr<Trajectory> circle = Circle();
  double length = 0.0;
  constexpr int kSteps = 20000;
  for (int k = 0; k < kSteps; ++k) {
    length += circle->Evaluate((k + 0.5) * circle->duration() / kSteps).v_w_b.norm() * circle->duration() / kSteps;
  }
  EXPECT_NEAR(length, 25.527, 0.005);
  const Eigen::AlignedBox3d box = PositionBounds(*circle);
  EXPECT_NEAR(box.max().x() - box.min().x(), 6.0, 1e-3);
}

TEST(SimTrajectoryTest, RichRotationTurnsAboutEveryBodyAxis) {
  const std::unique_ptr<Trajectory> t = RichRotation();
  Eigen::Vector3d peak = Eigen::Vector3d::Zero();
  for (double s = 0.0; s < t->t_end(); s += 0.01) peak = peak.cwiseMax(t->Evaluate(s).omega_b.cwiseAbs());
  EXPECT_GT(peak.minCoeff(), 0.5);  // rad/s on each of x, y, z
}

TEST(SimTrajectoryTest, SplineFitFollowsSmoothInput) {
  const std::unique_ptr<Trajectory> circle = Circle();
  const std::unique_ptr<Trajectory> spline = SplineOfCircle();
  // t = 0 of the fit is one knot (0.1 s) after the first pose.
  double max_position = 0.0, max_angle = 0.0;
  for (double t = 0.0; t <= spline->t_end(); t += 0.01) {
    const Pose a = circle->T_w_b(t + 0.1), b = spline->T_w_b(t);
    max_position = std::max(max_position, (a.p() - b.p()).norm());
    max_angle = std::max(max_angle, so3::AngularDistance(a.q(), b.q()));
  }
  // Smoothing bias ~ h^2 / 6 * |a| (|a| ~ 4 m/s^2 here) plus the +-h/2 window average.
  EXPECT_LT(max_position, 0.02);
  EXPECT_LT(max_angle * 180.0 / M_PI, 0.5);
  EXPECT_GT(spline->duration(), circle->duration() - 0.4);
}

TEST(SimTrajectoryTest, SplineFitRejectsBadInput) {
  const SplineFitOptions options;
  EXPECT_FALSE(FitSplineTrajectory({}, options).ok());
  io::Trajectory poses = {{0, Pose()}, {1'000'000, Pose()}};
  EXPECT_FALSE(FitSplineTrajectory(poses, options).ok()) << "1 ms of poses is shorter than the knots need";
  poses = {{0, Pose()}, {2'000'000'000, Pose()}, {1'000'000'000, Pose()}};
  const auto decreasing = FitSplineTrajectory(poses, options);
  ASSERT_FALSE(decreasing.ok());
  EXPECT_NE(decreasing.status().message().find("strictly increase"), std::string::npos);
  SplineFitOptions bad;
  bad.knot_spacing_s = 0.0;
  EXPECT_FALSE(bad.Validate().ok());
}

/// Noise-free, bias-free IMU of `trajectory` at 200 Hz, preintegrated over 1 s windows and
/// predicted from the true state: must land on the true pose.
void ExpectPreintegrationReproducesPoses(const Trajectory& trajectory) {
  std::vector<ImuSample> samples;
  for (int k = 0; k * 0.005 <= trajectory.t_end(); ++k) samples.push_back(trajectory.IdealImu(k * 0.005));
  for (double t0 = 0.2; t0 + 1.0 < trajectory.t_end(); t0 += 2.3) {
    const auto pre =
        ImuPreintegration::Create(samples, t0, t0 + 1.0, ImuNoise(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    ASSERT_TRUE(pre.ok()) << pre.status().message();
    const TrajectoryState s0 = trajectory.Evaluate(t0);
    const TrajectoryState s1 = trajectory.Evaluate(t0 + 1.0);
    NavState x0;
    x0.q_w_b = s0.T_w_b.q();
    x0.p_w_b = s0.T_w_b.p();
    x0.v_w_b = s0.v_w_b;
    const NavState x1 = pre->Predict(x0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), GravityWorld());
    EXPECT_LT((x1.p_w_b - s1.T_w_b.p()).norm(), 1e-3) << "t0 = " << t0;
    EXPECT_LT(so3::AngularDistance(x1.q_w_b, s1.T_w_b.q()) * 180.0 / M_PI, 0.01) << "t0 = " << t0;
    EXPECT_LT((x1.v_w_b - s1.v_w_b).norm(), 2e-3) << "t0 = " << t0;
  }
}

TEST(SimTrajectoryTest, PreintegratedIdealImuReproducesParametricPoses) {
  ExpectPreintegrationReproducesPoses(*Circle());
  ExpectPreintegrationReproducesPoses(*RichRotation());
}

TEST(SimTrajectoryTest, PreintegratedIdealImuReproducesGroundTruthSplinePoses) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  SplineFitOptions options;
  options.start_s = 20.0;
  options.duration_s = 30.0;
  for (const char* file : {"V1_01_easy.txt", "V1_02_medium.txt"}) {
    SCOPED_TRACE(file);
    const auto spline = LoadSplineTrajectory(test::SharedDataDir() + "/euroc_groundtruth/" + file, options);
    ASSERT_TRUE(spline.ok()) << spline.status().message();
    EXPECT_NEAR((*spline)->duration(), 30.0, 1e-9);
    ExpectPreintegrationReproducesPoses(**spline);
    // Realistic accelerations: the spline smooths Vicon jitter (a drone stays well below 2 g).
    double peak_accel = 0.0;
    for (double t = 0.0; t < (*spline)->t_end(); t += 0.005) {
      peak_accel = std::max(peak_accel, (*spline)->Evaluate(t).a_w_b.norm());
    }
    EXPECT_LT(peak_accel, 20.0);
    EXPECT_GT(peak_accel, 0.5);
  }
}

TEST(SimTrajectoryTest, IdealImuIsGravityWhenStatic) {
  RichRotationTrajectoryOptions options;
  options.amplitude_m.setZero();
  options.angle_amplitude_rad = Eigen::Vector3d(0.0, 0.0, 0.0);
  const ImuSample imu = MakeRichRotationTrajectory(options).value()->IdealImu(1.0);
  EXPECT_LT((imu.accel - Eigen::Vector3d(0, 0, kGravityMagnitude)).norm(), 1e-12);
  EXPECT_LT(imu.gyro.norm(), 1e-12);
}

}  // namespace
}  // namespace vio::sim
