#include "vio/core/preintegration.h"

#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "vio/core/draw_vector.h"
#include "vio/core/imu.h"
#include "vio/core/so3.h"

namespace vio {
namespace {

using ::testing::HasSubstr;
using Vector15d = Eigen::Matrix<double, 15, 1>;

// a sin(w t + phase) + slope t, with its first two derivatives.
struct Wave {
  double amplitude = 0.0;
  double frequency = 0.0;  // rad/s
  double phase = 0.0;
  double slope = 0.0;
  double Value(double t) const { return amplitude * std::sin(frequency * t + phase) + slope * t; }
  double Rate(double t) const { return amplitude * frequency * std::cos(frequency * t + phase) + slope; }
  double Acceleration(double t) const { return -amplitude * frequency * frequency * std::sin(frequency * t + phase); }
};

// Smooth body motion in world with rotation on all axes: R_w_b = Rz(yaw) Ry(pitch) Rx(roll).
// Angular rate and specific force are exact derivatives, independent of the code under test.
class AnalyticTrajectory {
 public:
  Eigen::Matrix3d R_w_b(double t) const {
    return (Eigen::AngleAxisd(yaw_.Value(t), Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch_.Value(t), Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll_.Value(t), Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }
  Eigen::Vector3d p_w_b(double t) const { return {x_.Value(t), y_.Value(t), z_.Value(t)}; }
  Eigen::Vector3d v_w_b(double t) const { return {x_.Rate(t), y_.Rate(t), z_.Rate(t)}; }
  Eigen::Vector3d a_w_b(double t) const { return {x_.Acceleration(t), y_.Acceleration(t), z_.Acceleration(t)}; }

  // R^T dR/dt = Hat(w_b) with w_b = Rx^T Ry^T yaw' e_z + Rx^T pitch' e_y + roll' e_x.
  Eigen::Vector3d AngularVelocityBody(double t) const {
    const Eigen::Matrix3d Rx = Eigen::AngleAxisd(roll_.Value(t), Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(pitch_.Value(t), Eigen::Vector3d::UnitY()).toRotationMatrix();
    return Rx.transpose() * Ry.transpose() * Eigen::Vector3d::UnitZ() * yaw_.Rate(t) +
           Rx.transpose() * Eigen::Vector3d::UnitY() * pitch_.Rate(t) + Eigen::Vector3d::UnitX() * roll_.Rate(t);
  }
  Eigen::Vector3d SpecificForceBody(double t) const { return R_w_b(t).transpose() * (a_w_b(t) - GravityWorld()); }

  NavState State(double t) const {
    NavState s;
    s.q_w_b = Eigen::Quaterniond(R_w_b(t));
    s.p_w_b = p_w_b(t);
    s.v_w_b = v_w_b(t);
    return s;
  }

  // Biased, noise-free IMU at `rate_hz` over [0, duration].
  std::vector<ImuSample> Imu(double duration, double rate_hz, const Eigen::Vector3d& bg,
                             const Eigen::Vector3d& ba) const {
    std::vector<ImuSample> samples;
    const int count = static_cast<int>(std::lround(duration * rate_hz));
    for (int k = 0; k <= count; ++k) {
      ImuSample s;
      s.t = k / rate_hz;
      s.gyro = AngularVelocityBody(s.t) + bg;
      s.accel = SpecificForceBody(s.t) + ba;
      samples.push_back(s);
    }
    return samples;
  }

 private:
  Wave roll_{0.3, 1.1, 0.2};
  Wave pitch_{0.2, 0.7, 0.5};
  Wave yaw_{0.5, 0.9, 0.0, 0.4};
  Wave x_{2.0, 0.8, 0.0, 0.3};
  Wave y_{1.5, 0.6, 1.57};
  Wave z_{0.5, 1.3, 0.3};
};

const Eigen::Vector3d kTrueBg(0.01, -0.02, 0.015);
const Eigen::Vector3d kTrueBa(0.1, -0.05, 0.08);

struct RelativeErrors {
  double rotation = 0.0;
  double velocity = 0.0;
  double position = 0.0;
};

// Prediction errors relative to the motion over the interval.
RelativeErrors PredictionErrors(const AnalyticTrajectory& truth, const ImuPreintegration& pre) {
  const NavState i = truth.State(pre.t_begin());
  const NavState j = truth.State(pre.t_end());
  const NavState predicted = pre.Predict(i, pre.linearization_bg(), pre.linearization_ba(), GravityWorld());
  RelativeErrors e;
  e.rotation = so3::AngularDistance(predicted.q_w_b, j.q_w_b) / so3::AngularDistance(i.q_w_b, j.q_w_b);
  e.velocity = (predicted.v_w_b - j.v_w_b).norm() / (j.v_w_b - i.v_w_b).norm();
  e.position = (predicted.p_w_b - j.p_w_b).norm() / (j.p_w_b - i.p_w_b).norm();
  return e;
}

ImuPreintegration MustCreate(const std::vector<ImuSample>& samples, double t_begin, double t_end,
                             const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  StatusOr<ImuPreintegration> pre = ImuPreintegration::Create(samples, t_begin, t_end, ImuNoise(), bg, ba);
  EXPECT_TRUE(pre.ok()) << pre.status().message();
  return std::move(pre).value();
}

void ExpectSameDeltas(const ImuPreintegration& a, const ImuPreintegration& b, double tol) {
  EXPECT_LT(so3::AngularDistance(a.delta_q(), b.delta_q()), tol);
  EXPECT_LT((a.delta_v() - b.delta_v()).norm(), tol);
  EXPECT_LT((a.delta_p() - b.delta_p()).norm(), tol);
  EXPECT_LT((a.covariance() - b.covariance()).norm(), tol * a.covariance().norm());
  EXPECT_LT((a.dR_dbg() - b.dR_dbg()).norm(), tol);
  EXPECT_LT((a.dv_dbg() - b.dv_dbg()).norm(), tol);
  EXPECT_LT((a.dv_dba() - b.dv_dba()).norm(), tol);
  EXPECT_LT((a.dp_dbg() - b.dp_dbg()).norm(), tol);
  EXPECT_LT((a.dp_dba() - b.dp_dba()).norm(), tol);
}

// The midpoint rule leaves ~2e-6 relative error over 1 s of this motion at 200 Hz (see the
// convergence test below), so the 1e-6 requirement is checked on finer samples of the motion.
constexpr double kFineRateHz = 800.0;

TEST(ImuPreintegration, NoiseFreePredictionMatchesAnalyticTrajectory) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(2.0, kFineRateHz, kTrueBg, kTrueBa);
  const ImuPreintegration pre = MustCreate(imu, 0.5, 1.5, kTrueBg, kTrueBa);
  EXPECT_EQ(pre.samples().size(), 801u);
  const RelativeErrors e = PredictionErrors(truth, pre);
  EXPECT_LT(e.rotation, 1e-6);
  EXPECT_LT(e.velocity, 1e-6);
  EXPECT_LT(e.position, 1e-6);
}

// The integration error falls as dt^2: halving the step from 200 Hz divides it by ~4.
TEST(ImuPreintegration, MidpointErrorIsSecondOrder) {
  const AnalyticTrajectory truth;
  const auto errors_at = [&](double rate_hz) {
    return PredictionErrors(truth, MustCreate(truth.Imu(2.0, rate_hz, kTrueBg, kTrueBa), 0.5, 1.5, kTrueBg, kTrueBa));
  };
  const RelativeErrors coarse = errors_at(200.0);
  const RelativeErrors fine = errors_at(400.0);
  EXPECT_LT(coarse.position, 5e-6);
  EXPECT_NEAR(coarse.rotation / fine.rotation, 4.0, 0.3);
  EXPECT_NEAR(coarse.velocity / fine.velocity, 4.0, 0.3);
  EXPECT_NEAR(coarse.position / fine.position, 4.0, 0.3);
}

TEST(ImuPreintegration, InterpolatesBoundariesBetweenSamples) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(2.0, kFineRateHz, kTrueBg, kTrueBa);
  const double t_begin = 0.5123;
  const double t_end = 1.5071;
  const ImuPreintegration pre = MustCreate(imu, t_begin, t_end, kTrueBg, kTrueBa);
  ASSERT_GE(pre.samples().size(), 3u);
  EXPECT_EQ(pre.samples().front().t, t_begin);
  EXPECT_EQ(pre.samples().back().t, t_end);
  EXPECT_DOUBLE_EQ(pre.dt(), t_end - t_begin);
  const RelativeErrors e = PredictionErrors(truth, pre);
  EXPECT_LT(e.rotation, 1e-6);
  EXPECT_LT(e.velocity, 1e-6);
  EXPECT_LT(e.position, 1e-6);

  // An interval inside one sample period holds just its two interpolated ends.
  const double period = 1.0 / kFineRateHz;
  const ImuPreintegration short_interval = MustCreate(imu, 0.5 + 0.2 * period, 0.5 + 0.7 * period, kTrueBg, kTrueBa);
  ASSERT_EQ(short_interval.samples().size(), 2u);
  EXPECT_TRUE(short_interval.samples()[1].gyro.isApprox(InterpolateImu(imu[400], imu[401], 0.5 + 0.7 * period).gyro));
}

// Monte Carlo over noisy IMU realisations (white noise and bias random walk) against the
// propagated covariance of [dtheta, dv, dp, dbg, dba].
TEST(ImuPreintegration, CovarianceMatchesMonteCarlo) {
  const AnalyticTrajectory truth;
  const ImuNoise noise;
  const double duration = 0.5;
  const double rate_hz = 200.0;
  const std::vector<ImuSample> clean = truth.Imu(duration, rate_hz, kTrueBg, kTrueBa);
  const ImuPreintegration reference = MustCreate(clean, 0.0, duration, kTrueBg, kTrueBa);
  const double dt = 1.0 / rate_hz;

  constexpr int kRealisations = 4000;
  std::mt19937 rng(20170101);
  std::normal_distribution<double> normal;
  const auto gaussian = [&](double sigma) -> Eigen::Vector3d { return vio::DrawVector<3>(normal, rng) * sigma; };
  std::vector<Vector15d> errors;
  errors.reserve(kRealisations);
  for (int r = 0; r < kRealisations; ++r) {
    std::vector<ImuSample> noisy = clean;
    Eigen::Vector3d bg_drift = Eigen::Vector3d::Zero();
    Eigen::Vector3d ba_drift = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < noisy.size(); ++k) {
      if (k > 0) {
        bg_drift += gaussian(noise.GyroBiasStepSigma(dt));
        ba_drift += gaussian(noise.AccelBiasStepSigma(dt));
      }
      noisy[k].gyro += bg_drift + gaussian(noise.GyroSampleSigma(dt));
      noisy[k].accel += ba_drift + gaussian(noise.AccelSampleSigma(dt));
    }
    StatusOr<ImuPreintegration> pre = ImuPreintegration::Create(noisy, 0.0, duration, noise, kTrueBg, kTrueBa);
    ASSERT_TRUE(pre.ok()) << pre.status().message();
    // Errors as the residual sees them: truth minus measurement, bias at t_end minus at t_begin.
    Vector15d e;
    e << so3::Log(pre->delta_q().conjugate() * reference.delta_q()), reference.delta_v() - pre->delta_v(),
        reference.delta_p() - pre->delta_p(), bg_drift, ba_drift;
    errors.push_back(e);
  }

  Vector15d mean = Vector15d::Zero();
  for (const Vector15d& e : errors) mean += e;
  mean /= kRealisations;
  Matrix15d sample_covariance = Matrix15d::Zero();
  for (const Vector15d& e : errors) sample_covariance += (e - mean) * (e - mean).transpose();
  sample_covariance /= kRealisations - 1;

  // 4000 draws: the relative standard error of a variance is sqrt(2 / 4000) ~ 2.2%.
  const Matrix15d& propagated = reference.covariance();
  for (int i = 0; i < 15; ++i) {
    EXPECT_NEAR(sample_covariance(i, i) / propagated(i, i), 1.0, 0.1) << "state " << i;
  }
  // The marked correlations (rotation-velocity through gravity, velocity-position, velocity and
  // position with the accel bias) must be there too, signs included; the standard error of a
  // sampled correlation is below 0.016 with 4000 draws.
  int strong_correlations = 0;
  for (int i = 0; i < 15; ++i) {
    for (int j = i + 1; j < 15; ++j) {
      const double expected = propagated(i, j) / std::sqrt(propagated(i, i) * propagated(j, j));
      if (std::abs(expected) < 0.15) continue;
      ++strong_correlations;
      const double sampled = sample_covariance(i, j) / std::sqrt(sample_covariance(i, i) * sample_covariance(j, j));
      EXPECT_NEAR(sampled, expected, 0.06) << "states " << i << ", " << j;
    }
  }
  EXPECT_EQ(strong_correlations, 11);
}

// Numeric derivative of the deltas with respect to bias component `index` (0-2 gyro, 3-5 accel),
// rows [dtheta, dv, dp], by central differences of re-integrations.
Eigen::Matrix<double, 9, 1> NumericBiasDerivative(const ImuPreintegration& pre, int index, double h) {
  const auto deltas = [&](double step) {
    Eigen::Matrix<double, 6, 1> b;
    b << pre.linearization_bg(), pre.linearization_ba();
    b(index) += step;
    ImuPreintegration perturbed = pre;
    perturbed.Reintegrate(b.head<3>(), b.tail<3>());
    Eigen::Matrix<double, 9, 1> d;
    d << so3::Log(pre.delta_q().conjugate() * perturbed.delta_q()), perturbed.delta_v(), perturbed.delta_p();
    return d;
  };
  return (deltas(h) - deltas(-h)) / (2.0 * h);
}

TEST(ImuPreintegration, BiasJacobiansMatchNumericDifferentiation) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(2.0, 200.0, kTrueBg, kTrueBa);
  const ImuPreintegration pre = MustCreate(imu, 0.3, 1.3, kTrueBg, kTrueBa);
  Eigen::Matrix<double, 9, 6> analytic = Eigen::Matrix<double, 9, 6>::Zero();
  analytic.block<3, 3>(0, 0) = pre.dR_dbg();
  analytic.block<3, 3>(3, 0) = pre.dv_dbg();
  analytic.block<3, 3>(3, 3) = pre.dv_dba();
  analytic.block<3, 3>(6, 0) = pre.dp_dbg();
  analytic.block<3, 3>(6, 3) = pre.dp_dba();
  Eigen::Matrix<double, 9, 6> numeric;
  for (int i = 0; i < 6; ++i) numeric.col(i) = NumericBiasDerivative(pre, i, 1e-5);
  EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-8 * analytic.cwiseAbs().maxCoeff())
      << "analytic\n"
      << analytic << "\nnumeric\n"
      << numeric;
}

TEST(ImuPreintegration, FirstOrderCorrectionApproximatesReintegration) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(2.0, 200.0, kTrueBg, kTrueBa);
  const ImuPreintegration pre = MustCreate(imu, 0.5, 1.5, kTrueBg, kTrueBa);
  const Eigen::Vector3d bg = kTrueBg + Eigen::Vector3d(2e-3, -1e-3, 1.5e-3);
  const Eigen::Vector3d ba = kTrueBa + Eigen::Vector3d(2e-2, -3e-2, 1e-2);
  const ImuPreintegration reintegrated = MustCreate(imu, 0.5, 1.5, bg, ba);

  // The first-order residual must be a small fraction of the change it models.
  const double rotation_change = so3::AngularDistance(pre.delta_q(), reintegrated.delta_q());
  const double rotation_residual = so3::AngularDistance(pre.CorrectedDeltaQ(bg), reintegrated.delta_q());
  EXPECT_LT(rotation_residual, 1e-2 * rotation_change);
  const double velocity_change = (pre.delta_v() - reintegrated.delta_v()).norm();
  const double velocity_residual = (pre.CorrectedDeltaV(bg, ba) - reintegrated.delta_v()).norm();
  EXPECT_LT(velocity_residual, 1e-2 * velocity_change);
  const double position_change = (pre.delta_p() - reintegrated.delta_p()).norm();
  const double position_residual = (pre.CorrectedDeltaP(bg, ba) - reintegrated.delta_p()).norm();
  EXPECT_LT(position_residual, 1e-2 * position_change);

  // At the linearization point the corrections vanish.
  EXPECT_LT(so3::AngularDistance(pre.CorrectedDeltaQ(kTrueBg), pre.delta_q()), 1e-15);
  EXPECT_EQ(pre.CorrectedDeltaV(kTrueBg, kTrueBa), pre.delta_v());
  EXPECT_EQ(pre.CorrectedDeltaP(kTrueBg, kTrueBa), pre.delta_p());

  // Predict uses the corrected deltas.
  const NavState state_i = truth.State(0.5);
  const NavState corrected = pre.Predict(state_i, bg, ba, GravityWorld());
  const NavState exact = reintegrated.Predict(state_i, bg, ba, GravityWorld());
  EXPECT_LT((corrected.p_w_b - exact.p_w_b).norm(), 1e-2 * position_change);
}

TEST(ImuPreintegration, ReintegratesOnlyAboveThresholds) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(2.0, 200.0, kTrueBg, kTrueBa);
  ImuPreintegration pre = MustCreate(imu, 0.5, 1.5, kTrueBg, kTrueBa);

  const Eigen::Vector3d small_bg = kTrueBg + Eigen::Vector3d(5e-3, 0.0, 0.0);
  const Eigen::Vector3d small_ba = kTrueBa + Eigen::Vector3d(0.0, 5e-2, 0.0);
  EXPECT_FALSE(pre.ReintegrateIfNeeded(small_bg, small_ba));
  EXPECT_EQ(pre.linearization_bg(), kTrueBg);
  EXPECT_EQ(pre.linearization_ba(), kTrueBa);

  const Eigen::Vector3d large_bg = kTrueBg + Eigen::Vector3d(0.0, 0.0, 2e-2);
  EXPECT_TRUE(pre.ReintegrateIfNeeded(large_bg, kTrueBa));
  EXPECT_EQ(pre.linearization_bg(), large_bg);
  ExpectSameDeltas(pre, MustCreate(imu, 0.5, 1.5, large_bg, kTrueBa), 1e-12);

  const Eigen::Vector3d large_ba = kTrueBa + Eigen::Vector3d(0.2, 0.0, 0.0);
  EXPECT_TRUE(pre.ReintegrateIfNeeded(large_bg, large_ba));
  EXPECT_EQ(pre.linearization_ba(), large_ba);
  ExpectSameDeltas(pre, MustCreate(imu, 0.5, 1.5, large_bg, large_ba), 1e-12);

  // Custom thresholds are honoured.
  EXPECT_TRUE(pre.ReintegrateIfNeeded(large_bg + Eigen::Vector3d(1e-3, 0.0, 0.0), large_ba, 1e-4, 1e-4));
}

TEST(ImuPreintegration, AppendEqualsIntegratingTheUnion) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(2.0, 200.0, kTrueBg, kTrueBa);
  const Eigen::Vector3d bg = kTrueBg + Eigen::Vector3d(1e-3, 2e-3, -1e-3);

  // Split on a sample: identical to one integration over the whole interval.
  ImuPreintegration first = MustCreate(imu, 0.5123, 1.0, bg, kTrueBa);
  const ImuPreintegration second = MustCreate(imu, 1.0, 1.4071, kTrueBg, kTrueBa);
  ASSERT_TRUE(first.Append(second).ok());
  EXPECT_EQ(first.t_begin(), 0.5123);
  EXPECT_EQ(first.t_end(), 1.4071);
  EXPECT_EQ(first.linearization_bg(), bg);
  ExpectSameDeltas(first, MustCreate(imu, 0.5123, 1.4071, bg, kTrueBa), 1e-12);

  // Split between samples: identical to integrating the union of the stored samples.
  ImuPreintegration a = MustCreate(imu, 0.5123, 0.9871, bg, kTrueBa);
  const ImuPreintegration b = MustCreate(imu, 0.9871, 1.4071, bg, kTrueBa);
  std::vector<ImuSample> joined = a.samples();
  joined.insert(joined.end(), b.samples().begin() + 1, b.samples().end());
  ASSERT_TRUE(a.Append(b).ok());
  EXPECT_EQ(a.samples().size(), joined.size());
  ExpectSameDeltas(a, MustCreate(joined, 0.5123, 1.4071, bg, kTrueBa), 1e-12);
}

TEST(ImuPreintegration, AppendRejectsIntervalsThatDoNotTouch) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(2.0, 200.0, kTrueBg, kTrueBa);
  ImuPreintegration first = MustCreate(imu, 0.5, 1.0, kTrueBg, kTrueBa);
  const ImuPreintegration later = MustCreate(imu, 1.01, 1.5, kTrueBg, kTrueBa);
  const Status s = first.Append(later);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("1.010000000"));
  EXPECT_EQ(first.t_end(), 1.0);
}

TEST(ImuPreintegration, AppendRejectsAnotherNoiseModel) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(2.0, 200.0, kTrueBg, kTrueBa);
  ImuPreintegration first = MustCreate(imu, 0.5, 1.0, kTrueBg, kTrueBa);
  ImuNoise other;
  other.accel_noise_density *= 2.0;
  const ImuPreintegration next = ImuPreintegration::Create(imu, 1.0, 1.5, other, kTrueBg, kTrueBa).value();
  const Status s = first.Append(next);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("noise model"));
  EXPECT_EQ(first.t_end(), 1.0);
}

ImuGapNoise TestGapNoise() {
  ImuGapNoise gap;
  gap.min_interval_s = 0.05;
  gap.gyro_noise_density = 0.2;
  gap.accel_noise_density = 1.0;
  return gap;
}

/// `imu` without the samples strictly inside (t0, t1).
std::vector<ImuSample> WithGap(const std::vector<ImuSample>& imu, double t0, double t1) {
  std::vector<ImuSample> kept;
  for (const ImuSample& s : imu) {
    if (s.t <= t0 || s.t >= t1) kept.push_back(s);
  }
  return kept;
}

// Across a gap the interpolated readings take the gap densities: the deltas are those of the
// interpolation, the rotation variance grows by the gap density^2 times the gap, and an interval
// without a gap is not touched by the gap model.
TEST(ImuPreintegration, StepsInsideAGapTakeTheGapNoise) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = WithGap(truth.Imu(2.0, 200.0, kTrueBg, kTrueBa), 1.0, 1.3);
  const ImuGapNoise gap = TestGapNoise();
  const ImuPreintegration plain = MustCreate(imu, 0.9, 1.5, kTrueBg, kTrueBa);
  const ImuPreintegration bridged = ImuPreintegration::Create(imu, 0.9, 1.5, ImuNoise(), kTrueBg, kTrueBa, gap).value();
  ASSERT_EQ(bridged.gaps().size(), 1u);
  EXPECT_NEAR(bridged.gaps()[0].first, 1.0, 1e-9);
  EXPECT_NEAR(bridged.gaps()[0].second, 1.3, 1e-9);
  EXPECT_EQ(bridged.delta_q().coeffs(), plain.delta_q().coeffs());
  EXPECT_EQ(bridged.delta_v(), plain.delta_v());
  EXPECT_EQ(bridged.delta_p(), plain.delta_p());
  const double rotation_variance = bridged.covariance().block<3, 3>(0, 0).trace() / 3.0;
  const double expected = std::pow(gap.gyro_noise_density, 2) * 0.3 + std::pow(ImuNoise().gyro_noise_density, 2) * 0.3;
  EXPECT_NEAR(rotation_variance / expected, 1.0, 0.02);
  EXPECT_GT(bridged.covariance()(3, 3), 1e4 * plain.covariance()(3, 3));
  // The bias random walks stay the sensor's.
  EXPECT_NEAR(bridged.covariance()(9, 9), plain.covariance()(9, 9), 1e-15);

  const ImuPreintegration no_gap = ImuPreintegration::Create(imu, 0.2, 0.8, ImuNoise(), kTrueBg, kTrueBa, gap).value();
  EXPECT_TRUE(no_gap.gaps().empty());
  EXPECT_EQ(no_gap.covariance(), MustCreate(imu, 0.2, 0.8, kTrueBg, kTrueBa).covariance());
}

// A frame inside the gap splits it; merging the two intervals keeps both parts of the gap.
TEST(ImuPreintegration, AppendKeepsTheGapsOfBothIntervals) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = WithGap(truth.Imu(2.0, 200.0, kTrueBg, kTrueBa), 1.0, 1.3);
  const ImuGapNoise gap = TestGapNoise();
  ImuPreintegration a = ImuPreintegration::Create(imu, 0.9, 1.15, ImuNoise(), kTrueBg, kTrueBa, gap).value();
  const ImuPreintegration b = ImuPreintegration::Create(imu, 1.15, 1.5, ImuNoise(), kTrueBg, kTrueBa, gap).value();
  std::vector<ImuSample> joined = a.samples();
  joined.insert(joined.end(), b.samples().begin() + 1, b.samples().end());
  ASSERT_TRUE(a.Append(b).ok());
  EXPECT_EQ(a.gaps().size(), 2u);
  ExpectSameDeltas(a, ImuPreintegration::Create(joined, 0.9, 1.5, ImuNoise(), kTrueBg, kTrueBa, gap).value(), 1e-12);

  ImuGapNoise other = gap;
  other.accel_noise_density *= 2.0;
  ImuPreintegration c = ImuPreintegration::Create(imu, 0.9, 1.15, ImuNoise(), kTrueBg, kTrueBa, gap).value();
  const Status s = c.Append(ImuPreintegration::Create(imu, 1.15, 1.5, ImuNoise(), kTrueBg, kTrueBa, other).value());
  EXPECT_THAT(s.message(), HasSubstr("noise"));
}

TEST(ImuPreintegration, RejectsAnInvalidGapModel) {
  const std::vector<ImuSample> imu = AnalyticTrajectory().Imu(1.0, 200.0, kTrueBg, kTrueBa);
  ImuGapNoise gap = TestGapNoise();
  gap.accel_noise_density = 0.0;
  const Status s = ImuPreintegration::Create(imu, 0.2, 0.8, ImuNoise(), kTrueBg, kTrueBa, gap).status();
  EXPECT_THAT(s.message(), HasSubstr("accel_noise_density"));
}

class ImuPreintegrationBadInput : public ::testing::Test {
 protected:
  Status CreateStatus(const std::vector<ImuSample>& samples, double t_begin = 0.2, double t_end = 0.8,
                      const ImuNoise& noise = ImuNoise()) const {
    return ImuPreintegration::Create(samples, t_begin, t_end, noise, kTrueBg, kTrueBa).status();
  }
  std::vector<ImuSample> imu_ = AnalyticTrajectory().Imu(1.0, 200.0, kTrueBg, kTrueBa);
};

TEST_F(ImuPreintegrationBadInput, UnsortedSamples) {
  std::swap(imu_[40].t, imu_[41].t);
  const Status s = CreateStatus(imu_);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("IMU sample 41"));
  EXPECT_THAT(s.message(), HasSubstr("strictly increasing"));
}

TEST_F(ImuPreintegrationBadInput, DuplicateTime) {
  imu_[12].t = imu_[11].t;
  const Status s = CreateStatus(imu_);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("IMU sample 12"));
}

TEST_F(ImuPreintegrationBadInput, NonFiniteValues) {
  std::vector<ImuSample> nan_gyro = imu_;
  nan_gyro[7].gyro.y() = std::numeric_limits<double>::quiet_NaN();
  Status s = CreateStatus(nan_gyro);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("IMU sample 7 (t = 0.035000000 s): gyro"));

  std::vector<ImuSample> inf_accel = imu_;
  inf_accel[9].accel.x() = std::numeric_limits<double>::infinity();
  s = CreateStatus(inf_accel);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("IMU sample 9"));
  EXPECT_THAT(s.message(), HasSubstr("accel"));

  std::vector<ImuSample> nan_time = imu_;
  nan_time[3].t = std::numeric_limits<double>::quiet_NaN();
  s = CreateStatus(nan_time);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("IMU sample 3"));

  s = CreateStatus(imu_, 0.2, std::numeric_limits<double>::quiet_NaN());
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("not finite"));
}

TEST_F(ImuPreintegrationBadInput, IntervalNotCovered) {
  Status s = CreateStatus(imu_, -0.1, 0.5);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("t_begin = -0.100000000 s"));
  s = CreateStatus(imu_, 0.5, 1.2);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("t_end = 1.200000000 s"));
  EXPECT_THAT(s.message(), HasSubstr("IMU sample 200"));
}

TEST_F(ImuPreintegrationBadInput, EmptyOrReversedInterval) {
  Status s = CreateStatus(imu_, 0.5, 0.5);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("not after t_begin"));
  s = CreateStatus(imu_, 0.6, 0.4);
  ASSERT_FALSE(s.ok());
  s = CreateStatus({imu_.front()}, 0.0, 0.1);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("at least 2 samples"));
}

TEST_F(ImuPreintegrationBadInput, InvalidNoise) {
  ImuNoise noise;
  noise.accel_random_walk = -1.0;
  const Status s = CreateStatus(imu_, 0.2, 0.8, noise);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("noise"));
}

// Over a single step the covariance must equal the continuous-time integral of white noise:
// var(dtheta) = sg^2 dt, var(dv) = sa^2 dt, cov(dv, dp) = sa^2 dt^2 / 2, var(dp) = sa^2 dt^3 / 3,
// and it must be positive definite (dv and dp are not fully correlated).
TEST(ImuPreintegration, OneStepCovarianceMatchesContinuousIntegration) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(1.0, 200.0, kTrueBg, kTrueBa);
  const ImuNoise noise;
  const double dt = 1.0 / 200.0;
  const ImuPreintegration pre = MustCreate(imu, 0.5, 0.5 + dt, kTrueBg, kTrueBa);
  ASSERT_EQ(pre.samples().size(), 2u);
  const Matrix15d& P = pre.covariance();
  const double sg2 = std::pow(noise.gyro_noise_density, 2);
  const double sa2 = std::pow(noise.accel_noise_density, 2);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(P(axis, axis) / (sg2 * dt), 1.0, 1e-3) << axis;
    EXPECT_NEAR(P(3 + axis, 3 + axis) / (sa2 * dt), 1.0, 1e-2) << axis;
    EXPECT_NEAR(P(3 + axis, 6 + axis) / (sa2 * dt * dt / 2), 1.0, 1e-2) << axis;
    EXPECT_NEAR(P(6 + axis, 6 + axis) / (sa2 * dt * dt * dt / 3), 1.0, 1e-2) << axis;
    EXPECT_NEAR(P(9 + axis, 9 + axis) / (std::pow(noise.gyro_random_walk, 2) * dt), 1.0, 1e-12) << axis;
    EXPECT_NEAR(P(12 + axis, 12 + axis) / (std::pow(noise.accel_random_walk, 2) * dt), 1.0, 1e-12) << axis;
  }
  EXPECT_EQ(Eigen::LLT<Matrix15d>(P).info(), Eigen::Success);
}

TEST(ImuPreintegration, CovarianceIsSymmetricPositiveDefinite) {
  const AnalyticTrajectory truth;
  const std::vector<ImuSample> imu = truth.Imu(2.0, 200.0, kTrueBg, kTrueBa);
  const ImuPreintegration pre = MustCreate(imu, 0.5, 1.5, kTrueBg, kTrueBa);
  EXPECT_EQ(pre.covariance(), pre.covariance().transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix15d> eig(pre.covariance());
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

}  // namespace
}  // namespace vio
