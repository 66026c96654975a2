// Stages 1-3 of the initializer on true (noisy, up-to-scale) camera poses of Huang et al.'s
// simulation, and the analytic Jacobians of the stage-1 factor.

#include <cmath>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include <ceres/manifold_test_utils.h>
#include <gtest/gtest.h>

#include "sim_fixture.h"
#include "vio/core/draw_vector.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/so3.h"
#include "vio/initializer/gyro_alignment.h"
#include "vio/initializer/gyro_rotation_factor.h"
#include "vio/initializer/inertial_alignment.h"

namespace vio {
namespace {

using test::AngleDeg;
using test::RotationErrorDeg;

GyroRotationMeasurement RandomMeasurement(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&](double s) -> Eigen::Vector3d { return vio::DrawVector<3>(u, rng) * s; };
  GyroRotationMeasurement m;
  m.delta_q = so3::ExpQuaternion(vec(0.5));
  m.dR_dbg = so3::Exp(vec(0.3)) * -0.1;
  m.bg_lin = vec(0.05);
  m.q_ci_cj = so3::ExpQuaternion(vec(0.5));
  m.omega_ci = vec(1.5);
  m.omega_cj = vec(1.5);
  return m;
}

TEST(GyroRotationFactor, AnalyticJacobiansMatchNumericDifferentiation) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr double kStep = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const GyroRotationMeasurement m = RandomMeasurement(rng);
    const Eigen::Quaterniond q = so3::ExpQuaternion(vio::DrawVector<3>(u, rng) * 2.0);
    const double dtd = 0.05 * u(rng);
    const Eigen::Vector3d bg = m.bg_lin + vio::DrawVector<3>(u, rng) * 0.02;
    GyroRotationJacobians J;
    const Eigen::Vector3d r0 = EvaluateGyroRotationResidual(m, q, dtd, bg, &J);
    Eigen::Matrix3d num_rot, num_bg;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(i) * kStep;
      num_rot.col(i) = (EvaluateGyroRotationResidual(m, q * so3::ExpQuaternion(e), dtd, bg) -
                        EvaluateGyroRotationResidual(m, q * so3::ExpQuaternion(-e), dtd, bg)) /
                       (2 * kStep);
      num_bg.col(i) =
          (EvaluateGyroRotationResidual(m, q, dtd, bg + e) - EvaluateGyroRotationResidual(m, q, dtd, bg - e)) /
          (2 * kStep);
    }
    const Eigen::Vector3d num_td =
        (EvaluateGyroRotationResidual(m, q, dtd + kStep, bg) - EvaluateGyroRotationResidual(m, q, dtd - kStep, bg)) /
        (2 * kStep);
    Eigen::Matrix3d num_camera;
    for (int i = 0; i < 3; ++i) {
      GyroRotationMeasurement plus = m, minus = m;
      plus.q_ci_cj = m.q_ci_cj * so3::ExpQuaternion(Eigen::Vector3d::Unit(i) * kStep);
      minus.q_ci_cj = m.q_ci_cj * so3::ExpQuaternion(-Eigen::Vector3d::Unit(i) * kStep);
      num_camera.col(i) =
          (EvaluateGyroRotationResidual(plus, q, dtd, bg) - EvaluateGyroRotationResidual(minus, q, dtd, bg)) /
          (2 * kStep);
    }
    EXPECT_LT((num_camera - J.d_camera).norm(), 1e-6 * (1.0 + num_camera.norm())) << "trial " << trial;
    EXPECT_LT((num_rot - J.d_rotation).norm(), 1e-6 * (1.0 + num_rot.norm())) << "trial " << trial;
    EXPECT_LT((num_bg - J.d_bg).norm(), 1e-6 * (1.0 + num_bg.norm())) << "trial " << trial;
    EXPECT_LT((num_td - J.d_td).norm(), 1e-6 * (1.0 + num_td.norm())) << "trial " << trial;
    EXPECT_TRUE(r0.allFinite());
  }
}

TEST(GyroRotationFactor, CeresAmbientJacobianComposesWithManifold) {
  std::mt19937_64 rng(11);
  const GyroRotationMeasurement m = RandomMeasurement(rng);
  const Eigen::Matrix3d sqrt_info = Eigen::Vector3d(3.0, 2.0, 1.0).asDiagonal();
  GyroRotationFactor factor(m, sqrt_info);
  const Eigen::Quaterniond q = so3::ExpQuaternion(Eigen::Vector3d(0.3, -1.2, 0.7));
  double qd[4] = {q.x(), q.y(), q.z(), q.w()};
  double dtd = 0.02;
  double bg[3] = {0.01, -0.02, 0.03};
  const double* params[3] = {qd, &dtd, bg};
  double residual[3];
  double j_q[12], j_td[3], j_bg[9];
  double* jacobians[3] = {j_q, j_td, j_bg};
  ASSERT_TRUE(factor.Evaluate(params, residual, jacobians));
  RightQuaternionManifold manifold;
  double plus_jacobian[12];
  manifold.PlusJacobian(qd, plus_jacobian);
  const Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> J_amb(j_q);
  const Eigen::Map<Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> J_plus(plus_jacobian);
  GyroRotationJacobians J;
  EvaluateGyroRotationResidual(m, q, dtd, Eigen::Vector3d(bg[0], bg[1], bg[2]), &J);
  EXPECT_LT((J_amb * J_plus - sqrt_info * J.d_rotation).norm(), 1e-9);
}

// The joint factor's Jacobians, composed with the manifolds, against central differences of its
// residual along each tangent direction.
TEST(VisualGyroRotationFactor, TangentJacobiansMatchNumericDifferentiation) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr double kStep = 1e-6;
  RightQuaternionManifold manifold;
  for (int trial = 0; trial < 10; ++trial) {
    const GyroRotationMeasurement m = RandomMeasurement(rng);
    const Eigen::Matrix3d sqrt_info = Eigen::Vector3d(3.0, 2.0, 1.0).asDiagonal();
    const VisualGyroRotationFactor factor(m, sqrt_info);
    auto random_q = [&]() { return so3::ExpQuaternion(vio::DrawVector<3>(u, rng) * 2.0); };
    const Eigen::Quaterniond qi = random_q(), qj = random_q(), qbc = random_q();
    double x[13] = {qi.x(), qi.y(),  qi.z(),  qi.w(),  qj.x(),  qj.y(),       qj.z(),
                    qj.w(), qbc.x(), qbc.y(), qbc.z(), qbc.w(), 0.03 * u(rng)};
    double bg[3] = {m.bg_lin.x() + 0.01, m.bg_lin.y() - 0.02, m.bg_lin.z()};
    auto evaluate = [&](const double* p0, const double* p1, const double* p2, const double* p3, const double* p4) {
      const double* params[5] = {p0, p1, p2, p3, p4};
      Eigen::Vector3d r;
      factor.Evaluate(params, r.data(), nullptr);
      return r;
    };
    const double* params[5] = {x, x + 4, x + 8, x + 12, bg};
    Eigen::Vector3d r0;
    double j_qi[12], j_qj[12], j_qbc[12], j_td[3], j_bg[9];
    double* jacobians[5] = {j_qi, j_qj, j_qbc, j_td, j_bg};
    ASSERT_TRUE(factor.Evaluate(params, r0.data(), jacobians));
    // Quaternion blocks: ambient Jacobian times the manifold's PlusJacobian against the tangent.
    const double* blocks[3] = {x, x + 4, x + 8};
    const double* ambient[3] = {j_qi, j_qj, j_qbc};
    for (int b = 0; b < 3; ++b) {
      double plus_jacobian[12];
      manifold.PlusJacobian(blocks[b], plus_jacobian);
      const Eigen::Map<const Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> J_amb(ambient[b]);
      const Eigen::Map<const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> J_plus(plus_jacobian);
      Eigen::Matrix3d numeric;
      for (int i = 0; i < 3; ++i) {
        double plus[4], minus[4];
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(i) * kStep;
        manifold.Plus(blocks[b], e.data(), plus);
        manifold.Plus(blocks[b], (-e).eval().data(), minus);
        const double* p_plus[3] = {x, x + 4, x + 8};
        const double* p_minus[3] = {x, x + 4, x + 8};
        p_plus[b] = plus;
        p_minus[b] = minus;
        numeric.col(i) = (evaluate(p_plus[0], p_plus[1], p_plus[2], x + 12, bg) -
                          evaluate(p_minus[0], p_minus[1], p_minus[2], x + 12, bg)) /
                         (2 * kStep);
      }
      EXPECT_LT((J_amb * J_plus - numeric).norm(), 1e-6 * (1.0 + numeric.norm()))
          << "trial " << trial << " block " << b;
    }
    double td_plus = x[12] + kStep, td_minus = x[12] - kStep;
    const Eigen::Vector3d num_td =
        (evaluate(x, x + 4, x + 8, &td_plus, bg) - evaluate(x, x + 4, x + 8, &td_minus, bg)) / (2 * kStep);
    EXPECT_LT((num_td - Eigen::Map<const Eigen::Vector3d>(j_td)).norm(), 1e-6 * (1.0 + num_td.norm()));
    Eigen::Matrix3d num_bg;
    for (int i = 0; i < 3; ++i) {
      double bp[3] = {bg[0], bg[1], bg[2]}, bm[3] = {bg[0], bg[1], bg[2]};
      bp[i] += kStep;
      bm[i] -= kStep;
      num_bg.col(i) = (evaluate(x, x + 4, x + 8, x + 12, bp) - evaluate(x, x + 4, x + 8, x + 12, bm)) / (2 * kStep);
    }
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J_bg(j_bg);
    EXPECT_LT((num_bg - J_bg).norm(), 1e-6 * (1.0 + num_bg.norm()));
  }
}

TEST(RightQuaternionManifold, Invariants) {
  using namespace ceres;  // NOLINT: the invariants macro names ceres' matchers unqualified
  RightQuaternionManifold manifold;
  const Eigen::Quaterniond q = so3::ExpQuaternion(Eigen::Vector3d(0.4, -0.9, 2.1));
  const Eigen::Quaterniond q2 = q * so3::ExpQuaternion(Eigen::Vector3d(0.1, 0.2, -0.3));
  const Eigen::VectorXd x = q.coeffs();
  const Eigen::VectorXd y = q2.coeffs();
  const Eigen::VectorXd delta = Eigen::Vector3d(0.05, -0.02, 0.1);
  EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, 1e-9);
}

TEST(LinearRotation, RecoversExtrinsicFromExactRotations) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Quaterniond q_b_c = so3::ExpQuaternion(Eigen::Vector3d(M_PI, 0.0, 0.0) * 0.999);
  std::vector<Eigen::Quaterniond> qb, qc;
  for (int k = 0; k < 15; ++k) {
    const Eigen::Quaterniond q_c = so3::ExpQuaternion(vio::DrawVector<3>(u, rng) * 0.3);
    qc.push_back(q_c);
    qb.push_back(q_b_c * q_c * q_b_c.conjugate());
  }
  qb[4] = so3::ExpQuaternion(Eigen::Vector3d(0.5, 0.0, 0.0));  // an outlier
  const LinearRotationResult r = SolveExtrinsicRotationLinear(qb, qc, 1.0 * M_PI / 180.0);
  EXPECT_LT(RotationErrorDeg(r.q_b_c, q_b_c), 0.05);
  EXPECT_GT(r.excitation, 0.1);
  EXPECT_GE(r.num_downweighted, 1);
}

TEST(LinearRotation, RotationAboutOneAxisHasNoExcitation) {
  const Eigen::Quaterniond q_b_c = so3::ExpQuaternion(Eigen::Vector3d(0.3, -0.5, 1.0));
  std::vector<Eigen::Quaterniond> qb, qc;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Quaterniond q_c = so3::ExpQuaternion(Eigen::Vector3d(0.0, 0.2 * std::sin(k), 0.0));
    qc.push_back(q_c);
    qb.push_back(q_b_c * q_c * q_b_c.conjugate());
  }
  const LinearRotationResult r = SolveExtrinsicRotationLinear(qb, qc, 1.0 * M_PI / 180.0);
  EXPECT_LT(r.excitation, 1e-6);
}

/// Stages 2 and 3's input from stage 1's result and the keyframes' preintegrations (kept alive by the caller).
InertialAlignmentInput AlignmentInput(const std::vector<CameraKeyframe>& kfs,
                                      const std::vector<ImuPreintegration>& pims, const GyroAlignmentResult& g) {
  InertialAlignmentInput input;
  input.keyframes = &kfs;
  input.preintegrations = &pims;
  input.q_b_c = g.q_b_c;
  return input;
}

struct StageCase {
  double td;
  uint64_t seed;
};

void PrintTo(const StageCase& c, std::ostream* os) { *os << test::TdSeedName(c.td, c.seed); }

class StagesOnTruePoses : public ::testing::TestWithParam<StageCase> {};

// Keyframes every 6 frames (0.3 s), 30 keyframes (9 s of the 20 s lap), SfM-like noise: 0.02 deg
// per pose and 1 mm-equivalent positions. Measured over the 5 cases: rotation 0.05-0.11 deg, td
// 0.15-1.05 ms, translation 7-24 mm, scale < 0.4 %, gravity < 0.1 deg. The td and translation bounds
// are therefore 1.5 ms and 3 cm here, not Huang's 1 ms / 2 cm: with this pose noise one case of five
// misses them (the full pipeline test measures the real SfM instead of assumed noise).
TEST_P(StagesOnTruePoses, RecoverCalibrationScaleAndGravity) {
  const StageCase c = GetParam();
  const sim::SimulatedSequence seq = test::HuangSequence(c.td, c.seed);
  const double sfm_scale = 0.37;
  const double start = 2.0;
  const std::vector<CameraKeyframe> kfs =
      test::TruthKeyframes(seq, start, 30, 6, sfm_scale, 0.02 * M_PI / 180.0, 0.001 * sfm_scale, c.seed);
  ASSERT_EQ(kfs.size(), 30u);
  const ImuBuffer imu = ImuBuffer::FromSamples(seq.ImuSamples()).value();
  const CameraCalibration& cam = seq.truth.cameras[0];

  GyroAlignmentOptions gyro_options;
  GyroAlignmentGuess guess;
  const GyroAlignmentResult g = AlignGyroscope(kfs, imu, seq.truth.imu.noise, gyro_options, guess);
  ASSERT_EQ(g.failure, InitFailure::kNone) << g.message;
  const double rot_err = RotationErrorDeg(g.q_b_c, cam.T_b_c.q());
  const double td_err_ms = std::abs(g.td - cam.td) * 1e3;
  const double bg_err = (g.bg - seq.bg0).norm();
  std::printf("td %+.3f seed %lu: rot %.4f deg, td %.3f ms, bg %.5f rad/s, compensations %d, excitation %.2f\n", c.td,
              static_cast<unsigned long>(c.seed), rot_err, td_err_ms, bg_err, g.td_compensations, g.linear.excitation);
  EXPECT_LT(rot_err, 0.15);
  EXPECT_LT(td_err_ms, 1.5);
  EXPECT_LT(bg_err, 0.003);
  // The reported uncertainty is consistent with the error (3 sigma and a floor for modelling error).
  EXPECT_LT(td_err_ms * 1e-3, 3.0 * std::sqrt(g.covariance(3, 3)) + 2e-4);

  ASSERT_EQ(g.num_keyframes, 30);
  StatusOr<std::vector<ImuPreintegration>> pims =
      PreintegrateKeyframes(kfs, imu, g.td, seq.truth.imu.noise, g.bg, Eigen::Vector3d::Zero());
  ASSERT_TRUE(pims.ok()) << pims.status().message();
  const InertialAlignmentInput input = AlignmentInput(kfs, *pims, g);
  InertialAlignmentOptions options;
  const InertialAlignmentResult s2 = SolveScaleGravityTranslation(input, options);
  ASSERT_EQ(s2.failure, InitFailure::kNone) << s2.message;
  const InertialAlignmentResult s3 = RefineScaleGravityTranslation(input, s2, options);
  ASSERT_EQ(s3.failure, InitFailure::kNone) << s3.message;

  const double true_scale = 1.0 / sfm_scale;
  const double scale_err_pct = std::abs(s3.scale / true_scale - 1.0) * 100.0;
  const double trans_err = (s3.p_b_c - cam.T_b_c.p()).norm();
  const Eigen::Vector3d g_true = test::TrueGravityC0(seq, start);
  const double grav_err = AngleDeg(s3.g_c0, g_true);
  const double ba_err = (s3.ba - seq.ba0).norm();
  std::printf("  stage2: scale %.2f%%, |g| %.3f; stage3: scale %.3f%%, p %.4f m, g %.3f deg, ba %.4f, sigma_p %.4f\n",
              std::abs(s2.scale / true_scale - 1.0) * 100.0, s2.gravity_magnitude_unconstrained, scale_err_pct,
              trans_err, grav_err, ba_err, std::sqrt(s3.p_b_c_covariance.diagonal().maxCoeff()));
  EXPECT_LT(scale_err_pct, 1.0);
  EXPECT_LT(trans_err, 0.03);
  EXPECT_LT(grav_err, 0.5);
  // The translation uncertainty is in line with the error (3 sigma plus a floor for modelling error).
  EXPECT_LT(trans_err, 3.0 * std::sqrt(s3.p_b_c_covariance.trace()) + 0.005);

  const std::vector<Eigen::Vector3d> v = RecoverVelocities(input, s3);
  // Speeds do not depend on the (arbitrary) world yaw.
  double max_speed_err = 0.0;
  for (size_t k = 0; k < kfs.size(); ++k) {
    const double t_imu = kfs[k].t_cam + cam.td;
    const double true_speed = seq.trajectory->Evaluate(t_imu).v_w_b.norm();
    max_speed_err = std::max(max_speed_err, std::abs(v[k].norm() - true_speed));
  }
  EXPECT_LT(max_speed_err, 0.05);
}

// The accelerometer-bias prior of stage 3: a tight one holds ba at zero, a loose one (the real-IMU
// preset's 0.1 m/s^2 against this sequence's |ba| of 0.14) keeps gravity as accurate as without it.
TEST(StagesOnTruePoses, AccelBiasPriorPullsTheBiasToZero) {
  const sim::SimulatedSequence seq = test::HuangSequence(0.0, 1);
  const double sfm_scale = 0.37, start = 2.0;
  const std::vector<CameraKeyframe> kfs =
      test::TruthKeyframes(seq, start, 30, 6, sfm_scale, 0.02 * M_PI / 180.0, 0.001 * sfm_scale, 1);
  const ImuBuffer imu = ImuBuffer::FromSamples(seq.ImuSamples()).value();
  const GyroAlignmentResult g =
      AlignGyroscope(kfs, imu, seq.truth.imu.noise, GyroAlignmentOptions(), GyroAlignmentGuess());
  ASSERT_EQ(g.failure, InitFailure::kNone) << g.message;
  StatusOr<std::vector<ImuPreintegration>> pims =
      PreintegrateKeyframes(kfs, imu, g.td, seq.truth.imu.noise, g.bg, Eigen::Vector3d::Zero());
  ASSERT_TRUE(pims.ok()) << pims.status().message();
  const InertialAlignmentInput input = AlignmentInput(kfs, *pims, g);
  const Eigen::Vector3d g_true = test::TrueGravityC0(seq, start);
  auto refine = [&](double prior_sigma) {
    InertialAlignmentOptions options;
    options.accel_bias_prior_sigma = prior_sigma;
    const InertialAlignmentResult s2 = SolveScaleGravityTranslation(input, options);
    EXPECT_EQ(s2.failure, InitFailure::kNone) << s2.message;
    return RefineScaleGravityTranslation(input, s2, options);
  };
  const InertialAlignmentResult free = refine(0.0), tight = refine(1e-5), loose = refine(0.1);
  ASSERT_EQ(free.failure, InitFailure::kNone) << free.message;
  ASSERT_EQ(tight.failure, InitFailure::kNone) << tight.message;
  ASSERT_EQ(loose.failure, InitFailure::kNone) << loose.message;
  ASSERT_GT(seq.ba0.norm(), 0.1);
  EXPECT_GT(free.ba.norm(), 0.05);
  EXPECT_LT(tight.ba.norm(), 0.01);
  EXPECT_LT(AngleDeg(loose.g_c0, g_true), 0.5);
  EXPECT_LT((loose.ba - seq.ba0).norm(), (tight.ba - seq.ba0).norm());
}

INSTANTIATE_TEST_SUITE_P(Huang, StagesOnTruePoses,
                         ::testing::Values(StageCase{0.0, 1}, StageCase{0.05, 2}, StageCase{-0.1, 3}, StageCase{0.1, 4},
                                           StageCase{-0.2, 5}),
                         [](const ::testing::TestParamInfo<StageCase>& param_info) {
                           return test::TdSeedName(param_info.param.td, param_info.param.seed);
                         });

TEST(StagesOnTruePoses, ConstantOrientationGivesNotEnoughRotation) {
  const sim::SimulatedSequence seq = test::HuangSequence(0.0, 9);
  std::vector<CameraKeyframe> kfs = test::TruthKeyframes(seq, 2.0, 20, 2, 1.0, 0.0, 0.0, 9);
  for (CameraKeyframe& kf : kfs) kf.T_c0_c = Pose(Eigen::Quaterniond::Identity(), kf.T_c0_c.p());
  // IMU of a body that does not rotate either: only the bias and noise remain.
  std::vector<ImuSample> samples = seq.ImuSamples();
  for (ImuSample& s : samples) s.gyro = seq.bg0;
  const ImuBuffer imu = ImuBuffer::FromSamples(samples).value();
  const GyroAlignmentResult g =
      AlignGyroscope(kfs, imu, seq.truth.imu.noise, GyroAlignmentOptions(), GyroAlignmentGuess());
  EXPECT_EQ(g.failure, InitFailure::kNotEnoughRotation) << ToString(g.failure);
}

}  // namespace
}  // namespace vio
