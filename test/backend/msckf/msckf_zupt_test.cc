// The MSCKF's zero-velocity update (vio/msckf/zupt.h): its Jacobian against numeric
// differentiation, the disparity detector, a simulated flight that stops and stands still (without
// the update the filter fails for lack of triangulable features; with it the filter keeps tracking
// at zero velocity), and a moving sequence on which the detector never fires (the run is then
// bit-identical to one with the update switched off).

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "msckf_fixture.h"
#include "vio/core/draw_vector.h"
#include "vio/core/so3.h"
#include "vio/msckf/msckf.h"
#include "vio/msckf/zupt.h"

namespace vio {
namespace {

using msckf::ImuState;
using msckf::kImuDim;

ImuState Perturbed(const ImuState& x, const Eigen::Matrix<double, kImuDim, 1>& dx) {
  ImuState y = x;
  y.q_w_b = (x.q_w_b * so3::ExpQuaternion(dx.segment<3>(msckf::kImuTheta))).normalized();
  y.p_w_b += dx.segment<3>(msckf::kImuP);
  y.v_w_b += dx.segment<3>(msckf::kImuV);
  y.bg += dx.segment<3>(msckf::kImuBg);
  y.ba += dx.segment<3>(msckf::kImuBa);
  return y;
}

TEST(MsckfZupt, JacobianMatchesNumericDifferentiation) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random3 = [&](double scale) -> Eigen::Vector3d { return vio::DrawVector<3>(normal, rng) * scale; };
  for (int trial = 0; trial < 5; ++trial) {
    ImuState x;
    x.q_w_b = so3::ExpQuaternion(random3(1.0));
    x.p_w_b = random3(2.0);
    x.v_w_b = random3(0.1);
    x.bg = random3(0.01);
    x.ba = random3(0.1);
    std::vector<ImuSample> samples(4);
    for (size_t k = 0; k < samples.size(); ++k) {
      samples[k].t = 0.005 * static_cast<double>(k);
      samples[k].gyro = random3(0.02);
      samples[k].accel = random3(9.81);
    }
    const ImuNoise noise;
    const msckf::ZeroVelocityMeasurement m =
        msckf::MakeZeroVelocityMeasurement(x, samples, noise, 0.005, 0.01, GravityWorld());
    ASSERT_EQ(m.residual.size(), 3 + 6 * 4);
    ASSERT_EQ(m.H.cols(), kImuDim);
    ASSERT_EQ(m.sigma.size(), m.residual.size());
    EXPECT_DOUBLE_EQ(m.sigma[0], 0.01);
    EXPECT_DOUBLE_EQ(m.sigma[3], noise.GyroSampleSigma(0.005));
    EXPECT_DOUBLE_EQ(m.sigma[6], noise.AccelSampleSigma(0.005));
    // r = z - h(x): dh/dx = -(dr/dx), central differences.
    constexpr double kEps = 1e-6;
    Eigen::MatrixXd numeric(m.residual.size(), kImuDim);
    for (int j = 0; j < kImuDim; ++j) {
      Eigen::Matrix<double, kImuDim, 1> dx = Eigen::Matrix<double, kImuDim, 1>::Zero();
      dx[j] = kEps;
      const Eigen::VectorXd plus =
          msckf::MakeZeroVelocityMeasurement(Perturbed(x, dx), samples, noise, 0.005, 0.01, GravityWorld()).residual;
      const Eigen::VectorXd minus =
          msckf::MakeZeroVelocityMeasurement(Perturbed(x, -dx), samples, noise, 0.005, 0.01, GravityWorld()).residual;
      numeric.col(j) = -(plus - minus) / (2.0 * kEps);
    }
    EXPECT_LT((numeric - m.H).cwiseAbs().maxCoeff(), 1e-6) << "analytic\n" << m.H << "\nnumeric\n" << numeric;
    // The measurement sees attitude, velocity and biases, never position; yaw about gravity is in
    // the null space of the attitude rows (it stays unobservable).
    EXPECT_EQ(m.H.middleCols<3>(msckf::kImuP).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::Vector3d yaw_b = x.q_w_b.conjugate() * Eigen::Vector3d::UnitZ();
    EXPECT_LT((m.H.middleCols<3>(msckf::kImuTheta) * yaw_b).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(MsckfZupt, DisparityIsTheMedianOverCommonFeatures) {
  auto feature = [](FeatureId id, double x) {
    FeatureObservation f;
    f.id = id;
    f.pixel = Eigen::Vector2d(x, 10.0);
    return f;
  };
  const std::vector<FeatureObservation> before = {feature(1, 0.0), feature(2, 0.0), feature(3, 0.0), feature(4, 0.0)};
  // Feature 5 is new, feature 4 lost; moves 0.1, 0.3, 50 (an outlier the median ignores).
  const std::vector<FeatureObservation> after = {feature(1, 0.1), feature(2, 0.3), feature(3, 50.0), feature(5, 9.0)};
  const std::optional<double> d = msckf::MedianPixelDisparity(before, after, 3);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 0.3, 1e-12);
  EXPECT_FALSE(msckf::MedianPixelDisparity(before, after, 4).has_value());
}

TEST(MsckfZupt, BadOptionsAreRejected) {
  MsckfOptions bad;
  bad.zupt_max_disparity_px = 0.0;
  Status s = bad.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("msckf.zupt_max_disparity_px"), std::string::npos) << s.message();
  bad = MsckfOptions();
  bad.zupt_chi2_probability = 1.0;
  s = bad.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("msckf.zupt_chi2_probability"), std::string::npos) << s.message();
  bad = MsckfOptions();
  bad.zupt_min_features = 0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = MsckfOptions();
  bad.zupt_velocity_sigma_m_s = -1.0;
  EXPECT_FALSE(bad.Validate().ok());
  EXPECT_TRUE(MsckfOptions().Validate().ok());
}

/// The circle, slowed smoothly (raised cosine on the speed) from t_stop_s over decel_s to a standstill.
class StoppingTrajectory final : public sim::Trajectory {
 public:
  StoppingTrajectory(std::shared_ptr<const sim::Trajectory> motion, double t_stop_s, double decel_s, double t_end_s)
      : Trajectory(0.0, t_end_s), motion_(std::move(motion)), t_stop_(t_stop_s), decel_(decel_s) {}

  sim::TrajectoryState Evaluate(double t) const override {
    t = std::clamp(t, t_begin(), t_end());
    double tau = t;  // time along the circle, its first and second derivative
    double rate = 1.0;
    double rate_dot = 0.0;
    if (t > t_stop_ + decel_) {
      tau = t_stop_ + 0.5 * decel_;
      rate = 0.0;
    } else if (t > t_stop_) {
      const double phase = M_PI * (t - t_stop_) / decel_;
      tau = t_stop_ + 0.5 * ((t - t_stop_) + decel_ / M_PI * std::sin(phase));
      rate = 0.5 * (1.0 + std::cos(phase));
      rate_dot = -0.5 * M_PI / decel_ * std::sin(phase);
    }
    const sim::TrajectoryState m = motion_->Evaluate(tau);
    sim::TrajectoryState s;
    s.T_w_b = m.T_w_b;
    s.v_w_b = m.v_w_b * rate;
    s.a_w_b = m.a_w_b * rate * rate + m.v_w_b * rate_dot;
    s.omega_b = m.omega_b * rate;
    return s;
  }

 private:
  std::shared_ptr<const sim::Trajectory> motion_;
  double t_stop_;
  double decel_;
};

using msckf_test::Fixture;

/// Huang's circle for 5 s, slowing down over 1.5 s, then standing still until t = 11 s. Pixel noise
/// 0.2 px: a tracker's jitter on a still image, well below the simulator's default white 1 px.
Fixture Stopping() {
  sim::Scenario scenario = msckf_test::ShortCircleScenario();
  scenario.trajectory.circle.duration_s = 20.0;
  scenario.trajectory.circle.laps = 0.5;
  scenario.features.pixel_noise_sigma = 0.2;
  StatusOr<std::unique_ptr<sim::Trajectory>> circle = sim::MakeCircleTrajectory(scenario.trajectory.circle);
  CHECK(circle.ok()) << circle.status().message();
  return msckf_test::MakeFixture(
      scenario,
      std::make_shared<StoppingTrajectory>(std::shared_ptr<const sim::Trajectory>(std::move(*circle)), 5.0, 1.5, 11.0));
}

/// Huang's moving circle (8 s), the simulator's default pixel noise.
Fixture Moving() { return msckf_test::MakeFixture(msckf_test::ShortCircleScenario()); }

struct RunResult {
  bool failed = false;
  EstimatorFailure failure = EstimatorFailure::kNone;
  double t_failed = 0.0;
  std::vector<MsckfSnapshot> snapshots;  ///< after every frame while tracking
};

RunResult RunFilter(const Fixture& f, bool zupt) {
  MsckfOptions options;
  options.zupt_enabled = zupt;
  MsckfSensors sensors;
  sensors.cameras = {f.sequence.truth.cameras[0]};
  sensors.imu_noise = f.sequence.truth.imu.noise;
  MsckfEstimator filter = std::move(MsckfEstimator::Create(options, sensors)).value();
  CHECK(filter.Start(f.handoff, f.frames, f.imu).ok());
  RunResult result;
  for (const TrackedFrame& frame : f.frames) {
    if (frame.t <= f.handoff.keyframes.back().t_cam) continue;
    (void)filter.AddFrame(frame, f.imu);
    if (filter.status() != EstimatorStatus::kTracking) {
      result.failed = true;
      result.failure = filter.failure();
      result.t_failed = frame.t;
      break;
    }
    result.snapshots.push_back(*filter.Snapshot());
  }
  return result;
}

TEST(MsckfZupt, StandstillFailsWithoutTheUpdateAndTracksWithIt) {
  const Fixture f = Stopping();
  constexpr double kStill = 6.5;  // s, IMU time from which the platform stands still

  const RunResult without = RunFilter(f, false);
  ASSERT_TRUE(without.failed) << "the standstill did not break the filter without a zero-velocity update";
  EXPECT_EQ(without.failure, EstimatorFailure::kTooFewTracks);
  EXPECT_GT(without.t_failed, kStill);

  const RunResult with = RunFilter(f, true);
  ASSERT_FALSE(with.failed) << ToString(with.failure) << " at " << with.t_failed << " s";
  ASSERT_FALSE(with.snapshots.empty());
  const MsckfSnapshot& last = with.snapshots.back();
  EXPECT_GT(f.frames.back().t, 10.5);
  EXPECT_GT(last.t_imu, 10.5);
  // Every frame of the last 4 s stood still (one update each) and grew no clone.
  EXPECT_GE(last.zero_velocity_updates, 70);
  int max_clones_still = 0;
  double max_speed_still = 0.0;
  double max_position_error = 0.0;
  for (const MsckfSnapshot& s : with.snapshots) {
    const sim::TrajectoryState truth = f.sequence.trajectory->Evaluate(s.t_imu);
    max_position_error = std::max(max_position_error, (s.T_w_b.p() - truth.T_w_b.p()).norm());
    if (s.t_imu > kStill + 0.5) {
      max_speed_still = std::max(max_speed_still, s.v_w_b.norm());
      max_clones_still = std::max(max_clones_still, s.num_clones);
    }
  }
  EXPECT_LT(max_speed_still, 0.02) << "m/s while standing still";
  EXPECT_LE(max_clones_still, MsckfOptions().max_clones + 1);
  EXPECT_LT(max_position_error, 0.15) << "m over the whole run";
  // Still: the position error against the truth does not grow. (The estimate itself may move: the
  // updates correct the position through its correlation with the velocity. Here the error goes from
  // 0.7 cm to 0.7 cm, at most 1.2 cm; in another noise draw it is 3.7 cm at the start of the
  // standstill and the updates bring it to 1.2 cm, a 2.6 cm move.)
  const MsckfSnapshot* at_still = nullptr;
  double max_error_still = 0.0;
  auto position_error = [&f](const MsckfSnapshot& s) {
    return (s.T_w_b.p() - f.sequence.trajectory->Evaluate(s.t_imu).T_w_b.p()).norm();
  };
  for (const MsckfSnapshot& s : with.snapshots) {
    if (s.t_imu <= kStill + 0.5) continue;
    if (at_still == nullptr) at_still = &s;
    max_error_still = std::max(max_error_still, position_error(s));
  }
  ASSERT_NE(at_still, nullptr);
  EXPECT_LT(max_error_still, position_error(*at_still) + 0.01);
  std::printf(
      "standstill: %d zero-velocity updates, max |v| %.4f m/s, max position error %.3f m, "
      "without: failed at %.2f s\n",
      last.zero_velocity_updates, max_speed_still, max_position_error, without.t_failed);
}

TEST(MsckfZupt, DetectorDoesNotFireWhileMoving) {
  const Fixture f = Moving();
  const RunResult with = RunFilter(f, true);
  const RunResult without = RunFilter(f, false);
  ASSERT_FALSE(with.failed);
  ASSERT_FALSE(without.failed);
  ASSERT_EQ(with.snapshots.size(), without.snapshots.size());
  ASSERT_GT(with.snapshots.size(), 100u);
  EXPECT_EQ(with.snapshots.back().zero_velocity_updates, 0);
  for (size_t k = 0; k < with.snapshots.size(); ++k) {
    ASSERT_EQ(with.snapshots[k].T_w_b.p(), without.snapshots[k].T_w_b.p()) << "frame " << k;
    ASSERT_EQ(with.snapshots[k].v_w_b, without.snapshots[k].v_w_b) << "frame " << k;
  }
}

}  // namespace
}  // namespace vio
