// EstimatorOptions::pose_covariance: the sliding window's covariance of the newest pose on Huang et
// al.'s simulated circle (feature level, 1 px noise, IMU noise and bias random walk). The option
// must not change the estimate; the covariance must be a covariance (symmetric, positive definite)
// and be of the actual errors' magnitude where the window's gauge allows a comparison with the
// truth: the tilt (roll and pitch), which gravity makes observable, unlike position and yaw.

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "sim_circle.h"
#include "vio/core/cpu_time.h"
#include "vio/core/stats.h"

namespace vio {
namespace {

using estimator_bench::SimRun;

const estimator_test::CircleData& Circle() { return estimator_test::SimulatedCircle(/*seed=*/5); }

SimRun RunCircle(bool pose_covariance) {
  const estimator_test::CircleData& d = Circle();
  BackendOptions options = estimator_bench::DeterministicOptions();
  options.estimator.pose_covariance = pose_covariance;
  EstimatorSensors sensors;
  sensors.cameras = {d.sequence.truth.cameras[0]};
  sensors.imu_noise = d.sequence.truth.imu.noise;
  StatusOr<SlidingWindowEstimator> estimator = SlidingWindowEstimator::Create(options, sensors);
  CHECK(estimator.ok()) << estimator.status().message();
  const InitEstimate handoff = estimator_bench::TruthHandoff(d.sequence, d.frames, {});
  return estimator_bench::RunEstimator(&*estimator, d.sequence, d.frames, handoff);
}

// The tilt error (world x, y components of the rotation error) and its covariance. With
// R_true = R_est Exp(dtheta), the world-frame error is R_est dtheta.
struct TiltError {
  Eigen::Vector2d error;
  Eigen::Matrix2d covariance;
};
TiltError Tilt(const estimator_bench::SimRunFrame& f) {
  const Eigen::Matrix3d R = f.output.T_w_b.q().toRotationMatrix();
  const Eigen::Vector3d dtheta_b = so3::Log(f.output.T_w_b.q().conjugate() * f.T_w_b_true.q());
  const Eigen::Matrix3d world_covariance = R * f.output.pose_covariance->topLeftCorner<3, 3>() * R.transpose();
  return {(R * dtheta_b).head<2>(), world_covariance.topLeftCorner<2, 2>()};
}

TEST(EstimatorCovariance, OffByDefaultAndLeavesTheEstimateUnchanged) {
  EXPECT_FALSE(BackendOptions().estimator.pose_covariance);
  // Processor time of each run, printed for the README (not asserted); the simulation first.
  Circle();
  double cpu_ms = ThreadCpuMs();
  const SimRun off = RunCircle(false);
  const double off_cpu_ms = ThreadCpuMs() - cpu_ms;
  cpu_ms = ThreadCpuMs();
  const SimRun on = RunCircle(true);
  const double on_cpu_ms = ThreadCpuMs() - cpu_ms;
  std::printf("%zu frames: estimator processor time %.2f ms per frame without the covariance, %.2f ms with it\n",
              off.frames.size(), off_cpu_ms / off.frames.size(), on_cpu_ms / on.frames.size());
  ASSERT_EQ(off.final_status, EstimatorStatus::kTracking) << off.last_error;
  ASSERT_EQ(on.frames.size(), off.frames.size());
  for (size_t k = 0; k < off.frames.size(); ++k) {
    EXPECT_FALSE(off.frames[k].output.pose_covariance.has_value());
    ASSERT_EQ(on.frames[k].output.T_w_b.p(), off.frames[k].output.T_w_b.p()) << "frame " << k;
    ASSERT_EQ(on.frames[k].output.T_w_b.q().coeffs(), off.frames[k].output.T_w_b.q().coeffs()) << "frame " << k;
  }
}

// The window's covariance shrinks as marginalization priors accumulate while the tilt error,
// coupled to the accelerometer bias, varies slowly: it is overconfident. Measured (Release, 357
// frames each): RMS tilt error / RMS tilt sigma 0.60, 0.75, 1.30 (this seed), 1.19, 1.48 on seeds
// 3-7 (mean tilt NEES 3.2, 12.6, 16.9, 16.9, 35.7 for 2 dof, the late frames' small sigmas). The
// bounds hold the ratio to [1/3, 3]: an estimator that dropped the IMU or the priors (sigmas far
// too large) or reported one frame's reprojection noise (far too small) falls outside.
TEST(EstimatorCovariance, IsPositiveDefiniteAndOfTheTiltErrorsMagnitude) {
  const SimRun run = RunCircle(true);
  ASSERT_EQ(run.final_status, EstimatorStatus::kTracking) << run.last_error;
  ASSERT_GT(run.frames.size(), 300u);
  double tilt_nees = 0.0, tilt_error_ms = 0.0, tilt_variance = 0.0;
  std::vector<double> position_sigma_m, rotation_sigma_deg;
  for (const auto& f : run.frames) {
    ASSERT_TRUE(f.output.pose_covariance.has_value()) << "t " << f.output.t_cam;
    const PoseCovariance& P = *f.output.pose_covariance;
    ASSERT_TRUE(P.allFinite());
    EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-12 * P.cwiseAbs().maxCoeff());
    const Eigen::SelfAdjointEigenSolver<PoseCovariance> eigen(P);
    ASSERT_GT(eigen.eigenvalues().minCoeff(), 0.0) << "t " << f.output.t_cam;
    const TiltError tilt = Tilt(f);
    const double n = static_cast<double>(run.frames.size());
    tilt_nees += tilt.error.dot(tilt.covariance.ldlt().solve(tilt.error)) / n;
    tilt_error_ms += tilt.error.squaredNorm() / n;
    tilt_variance += tilt.covariance.trace() / n;
    position_sigma_m.push_back(std::sqrt(P.bottomRightCorner<3, 3>().trace()));
    rotation_sigma_deg.push_back(std::sqrt(P.topLeftCorner<3, 3>().trace()) * 180.0 / M_PI);
  }
  const double ratio = std::sqrt(tilt_error_ms / tilt_variance);
  std::printf(
      "frames %zu: RMS tilt error / RMS tilt sigma %.2f, mean tilt NEES %.2f (dof 2); median sigma position %.4f m, "
      "rotation %.4f deg\n",
      run.frames.size(), ratio, tilt_nees, Median(position_sigma_m), Median(rotation_sigma_deg));
  EXPECT_GT(ratio, 1.0 / 3.0);
  EXPECT_LT(ratio, 3.0);
}

}  // namespace
}  // namespace vio
