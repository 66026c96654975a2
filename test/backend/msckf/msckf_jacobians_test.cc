// The MSCKF's analytic Jacobians against central differences at random states, each in the
// perturbation convention of vio/msckf/state.h: the SO(3) x R3 interpolation (eq. 28), the
// raw-pixel measurement (pose, landmark, extrinsic, intrinsics of both camera models), the
// interpolated measurement of a non-base camera (both clones, td), and the IMU transition matrix.

#include <functional>
#include <random>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include "core/numeric_diff.h"
#include "vio/core/draw_vector.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/so3.h"
#include "vio/msckf/interpolation.h"
#include "vio/msckf/measurement.h"
#include "vio/msckf/propagation.h"

namespace vio::msckf {
namespace {

using test::NumericJacobian;

constexpr int kRandomStates = 20;

Pose RandomPose(std::mt19937_64* rng, double rotation_scale = 3.0, double translation_scale = 2.0) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d phi = vio::DrawVector<3>(n, *rng);
  const Eigen::Vector3d p = vio::DrawVector<3>(n, *rng);
  return Pose(so3::ExpQuaternion(phi.normalized() * std::fmod(phi.norm(), rotation_scale)), translation_scale * p);
}

/// Right perturbation of the rotation, additive position: [dtheta, dp].
Pose Perturb(const Pose& T, const Eigen::VectorXd& d) {
  return Pose(T.q() * so3::ExpQuaternion(d.head<3>()), T.p() + d.tail<3>());
}

/// The inverse: [Log(R_a^T R_b), p_b - p_a].
Eigen::VectorXd Difference(const Pose& a, const Pose& b) {
  Eigen::VectorXd d(6);
  d << so3::Log(a.q().conjugate() * b.q()), b.p() - a.p();
  return d;
}

TEST(MsckfJacobians, InterpolationMatchesNumericAtRandomStates) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int trial = 0; trial < kRandomStates; ++trial) {
    const Pose T1 = RandomPose(&rng);
    // The second clone within 1 rad of the first, as consecutive clones are.
    const Pose T2 = T1 * RandomPose(&rng, 1.0, 0.3);
    const double lambda = uniform(rng);
    InterpolationJacobians J;
    const Pose Tk = InterpolatePose(T1, T2, lambda, &J);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
    const Eigen::MatrixXd n1 = NumericJacobian(
        [&](const Eigen::VectorXd& d) { return Difference(Tk, InterpolatePose(Perturb(T1, d), T2, lambda, nullptr)); },
        zero);
    const Eigen::MatrixXd n2 = NumericJacobian(
        [&](const Eigen::VectorXd& d) { return Difference(Tk, InterpolatePose(T1, Perturb(T2, d), lambda, nullptr)); },
        zero);
    const Eigen::MatrixXd nl = NumericJacobian(
        [&](const Eigen::VectorXd& d) { return Difference(Tk, InterpolatePose(T1, T2, lambda + d[0], nullptr)); },
        Eigen::VectorXd::Zero(1));
    EXPECT_LT((J.d_k_d_1 - n1).norm(), 1e-6) << "trial " << trial << "\n" << J.d_k_d_1 << "\n\n" << n1;
    EXPECT_LT((J.d_k_d_2 - n2).norm(), 1e-6) << "trial " << trial << "\n" << J.d_k_d_2 << "\n\n" << n2;
    EXPECT_LT((J.d_k_d_lambda - nl).norm(), 1e-6) << "trial " << trial;
  }
}

struct CameraCase {
  CameraModelType type;
  Eigen::VectorXd params;
};

std::vector<CameraCase> Cameras() {
  Eigen::VectorXd radtan(8), kb(8);
  radtan << 458.6, 457.3, 367.2, 248.4, -0.28, 0.074, 0.0002, 1.8e-5;
  kb << 380.0, 381.0, 320.0, 240.0, 0.01, -0.005, 0.002, -0.001;
  return {{CameraModelType::kPinholeRadtan, radtan}, {CameraModelType::kKannalaBrandt, kb}};
}

/// A point in front of camera T_w_c, 1-6 m away, near the optical axis.
Eigen::Vector3d PointInView(const Pose& T_w_c, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::uniform_real_distribution<double> depth(1.0, 6.0);
  const double z = depth(*rng);
  const double y = u(*rng) * z;  // drawn before x: see vio::DrawVector
  const double x = u(*rng) * z;
  return T_w_c * Eigen::Vector3d(x, y, z);
}

TEST(MsckfJacobians, MeasurementMatchesNumericAtRandomStates) {
  std::mt19937_64 rng(12);
  for (const CameraCase& cc : Cameras()) {
    StatusOr<std::unique_ptr<CameraModel>> model = CameraModel::Create(cc.type, 752, 480, cc.params);
    ASSERT_TRUE(model.ok()) << model.status().message();
    const CameraModel& camera = **model;
    for (int trial = 0; trial < kRandomStates; ++trial) {
      const Pose T_w_b = RandomPose(&rng);
      const Pose T_b_c = RandomPose(&rng, 3.0, 0.1);
      const Eigen::Vector3d p_w = PointInView(T_w_b * T_b_c, &rng);
      Eigen::Vector2d uv;
      ProjectionJacobians J;
      ASSERT_TRUE(ProjectPoint(T_w_b, T_b_c, camera, p_w, &uv, &J));
      auto pixel = [&](const Pose& pose, const Pose& extrinsic, const CameraModel& cam, const Eigen::Vector3d& p) {
        Eigen::Vector2d out;
        EXPECT_TRUE(ProjectPoint(pose, extrinsic, cam, p, &out, nullptr));
        return Eigen::VectorXd(out);
      };
      const Eigen::VectorXd zero6 = Eigen::VectorXd::Zero(6);
      const Eigen::MatrixXd n_pose = NumericJacobian(
          [&](const Eigen::VectorXd& d) { return pixel(Perturb(T_w_b, d), T_b_c, camera, p_w); }, zero6);
      const Eigen::MatrixXd n_ext = NumericJacobian(
          [&](const Eigen::VectorXd& d) { return pixel(T_w_b, Perturb(T_b_c, d), camera, p_w); }, zero6);
      const Eigen::MatrixXd n_point = NumericJacobian(
          [&](const Eigen::VectorXd& p) { return pixel(T_w_b, T_b_c, camera, Eigen::Vector3d(p)); }, p_w);
      const Eigen::MatrixXd n_intr = NumericJacobian(
          [&](const Eigen::VectorXd& params) {
            std::unique_ptr<CameraModel> c = camera.Clone();
            c->set_params(params);
            return pixel(T_w_b, T_b_c, *c, p_w);
          },
          camera.params());
      // Pixels are O(500): relative tolerances.
      EXPECT_LT((J.d_pose - n_pose).norm(), 1e-5 * (1.0 + n_pose.norm())) << ToString(cc.type) << " " << trial;
      EXPECT_LT((J.d_extrinsic - n_ext).norm(), 1e-5 * (1.0 + n_ext.norm())) << ToString(cc.type) << " " << trial;
      EXPECT_LT((J.d_point - n_point).norm(), 1e-5 * (1.0 + n_point.norm())) << ToString(cc.type) << " " << trial;
      EXPECT_LT((J.d_intrinsics - n_intr).norm(), 1e-5 * (1.0 + n_intr.norm())) << ToString(cc.type) << " " << trial;
    }
  }
}

TEST(MsckfJacobians, InterpolatedMeasurementMatchesNumericForClonesAndTimeOffset) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> uniform(0.05, 0.95);
  const CameraCase cc = Cameras()[0];
  StatusOr<std::unique_ptr<CameraModel>> model = CameraModel::Create(cc.type, 752, 480, cc.params);
  ASSERT_TRUE(model.ok());
  const CameraModel& camera = **model;
  const double interval = 0.05;  // s between the clones
  for (int trial = 0; trial < kRandomStates; ++trial) {
    const Pose T1 = RandomPose(&rng);
    const Pose T2 = T1 * RandomPose(&rng, 0.3, 0.1);
    const Pose T_b_c = RandomPose(&rng, 3.0, 0.1);
    const double lambda = uniform(rng);
    const Eigen::Vector3d p_w = PointInView(InterpolatePose(T1, T2, lambda, nullptr) * T_b_c, &rng);
    Eigen::Vector2d uv;
    InterpolatedProjectionJacobians J;
    ASSERT_TRUE(ProjectInterpolated(T1, T2, lambda, interval, T_b_c, camera, p_w, &uv, &J));
    auto pixel = [&](const Pose& a, const Pose& b, double l) {
      Eigen::Vector2d out;
      EXPECT_TRUE(ProjectInterpolated(a, b, l, interval, T_b_c, camera, p_w, &out, nullptr));
      return Eigen::VectorXd(out);
    };
    const Eigen::VectorXd zero6 = Eigen::VectorXd::Zero(6);
    const Eigen::MatrixXd n1 =
        NumericJacobian([&](const Eigen::VectorXd& d) { return pixel(Perturb(T1, d), T2, lambda); }, zero6);
    const Eigen::MatrixXd n2 =
        NumericJacobian([&](const Eigen::VectorXd& d) { return pixel(T1, Perturb(T2, d), lambda); }, zero6);
    // td_i moves the exposure on the base clock, hence lambda by dtd / interval.
    const Eigen::MatrixXd n_td =
        NumericJacobian([&](const Eigen::VectorXd& d) { return pixel(T1, T2, lambda + d[0] / interval); },
                        Eigen::VectorXd::Zero(1), 1e-7);
    EXPECT_LT((J.d_clone_1 - n1).norm(), 1e-5 * (1.0 + n1.norm())) << trial;
    EXPECT_LT((J.d_clone_2 - n2).norm(), 1e-5 * (1.0 + n2.norm())) << trial;
    EXPECT_LT((J.d_td_i - n_td).norm(), 1e-4 * (1.0 + n_td.norm())) << trial << "\n" << J.d_td_i << "\n" << n_td;
  }
}

/// 200 Hz samples over [0, 1] s of a smooth, rotating, accelerating motion.
ImuBuffer RandomImu(std::mt19937_64* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w0 = vio::DrawVector<3>(n, *rng);
  const Eigen::Vector3d a0 = vio::DrawVector<3>(n, *rng) + Eigen::Vector3d(0.0, 0.0, 9.81);
  ImuBuffer imu;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.005 * k;
    ImuSample s;
    s.t = t;
    s.gyro = w0 * std::cos(3.0 * t) + Eigen::Vector3d(0.2, -0.1, 0.3);
    s.accel = a0 + Eigen::Vector3d(std::sin(5.0 * t), std::cos(4.0 * t), 0.5 * std::sin(2.0 * t));
    CHECK(imu.Add(s).ok());
  }
  return imu;
}

/// State + error vector [dtheta, dp, dv, dbg, dba] (vio/msckf/state.h).
ImuState PerturbState(const ImuState& s, const Eigen::VectorXd& d) {
  ImuState out = s;
  out.q_w_b = s.q_w_b * so3::ExpQuaternion(d.segment<3>(kImuTheta));
  out.p_w_b += d.segment<3>(kImuP);
  out.v_w_b += d.segment<3>(kImuV);
  out.bg += d.segment<3>(kImuBg);
  out.ba += d.segment<3>(kImuBa);
  return out;
}

Eigen::VectorXd StateDifference(const ImuState& a, const ImuState& b) {
  Eigen::VectorXd d(kImuDim);
  d << so3::Log(a.q_w_b.conjugate() * b.q_w_b), b.p_w_b - a.p_w_b, b.v_w_b - a.v_w_b, b.bg - a.bg, b.ba - a.ba;
  return d;
}

ImuState RandomState(std::mt19937_64* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  ImuState s;
  s.t = 0.1;
  const Pose T = RandomPose(rng);
  s.q_w_b = T.q();
  s.p_w_b = T.p();
  s.v_w_b = vio::DrawVector<3>(n, *rng);
  s.bg = 0.01 * vio::DrawVector<3>(n, *rng);
  s.ba = 0.1 * vio::DrawVector<3>(n, *rng);
  return s;
}

TEST(MsckfPropagation, TransitionMatrixMatchesNumericJacobian) {
  std::mt19937_64 rng(14);
  const ImuNoise noise;
  for (int trial = 0; trial < 5; ++trial) {
    const ImuBuffer imu = RandomImu(&rng);
    const ImuState s = RandomState(&rng);
    const double t_end = 0.1 + 0.05 * (trial + 1);
    const StatusOr<PropagationResult> result = PropagateImu(s, s, t_end, imu, noise);
    ASSERT_TRUE(result.ok()) << result.status().message();
    const Eigen::MatrixXd numeric = NumericJacobian(
        [&](const Eigen::VectorXd& d) {
          const ImuState start = PerturbState(s, d);
          const StatusOr<PropagationResult> r = PropagateImu(start, start, t_end, imu, noise);
          return StateDifference(result->state, r->state);
        },
        Eigen::VectorXd::Zero(kImuDim), 1e-6);
    // The bias columns are first order (the preintegration's bias Jacobians) against a full
    // re-integration: their error grows with the interval squared, hence the looser bound there.
    EXPECT_LT((result->Phi.leftCols<9>() - numeric.leftCols(9)).norm(), 1e-6) << trial << "\n"
                                                                              << result->Phi << "\n\n"
                                                                              << numeric;
    EXPECT_LT((result->Phi.rightCols<6>() - numeric.rightCols(6)).norm(), 2e-3 * (1.0 + numeric.rightCols(6).norm()))
        << trial << "\n"
        << result->Phi.rightCols<6>() << "\n\n"
        << numeric.rightCols(6);
    // Noise: symmetric positive semi-definite.
    EXPECT_LT((result->Q - result->Q.transpose()).norm(), 1e-15);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(result->Q).eigenvalues().minCoeff(), -1e-18);
  }
}

/// The unobservable directions of the IMU error state (yaw about gravity, global position).
Eigen::Matrix<double, kImuDim, 4> Nullspace(const ImuState& s) {
  const Eigen::Vector3d g = Eigen::Vector3d::UnitZ();
  Eigen::Matrix<double, kImuDim, 4> N = Eigen::Matrix<double, kImuDim, 4>::Zero();
  N.block<3, 1>(kImuTheta, 0) = s.q_w_b.conjugate() * g;
  N.block<3, 1>(kImuP, 0) = -Hat(s.p_w_b) * g;
  N.block<3, 1>(kImuV, 0) = -Hat(s.v_w_b) * g;
  N.block<3, 3>(kImuP, 1).setIdentity();
  return N;
}

// First-estimate Jacobians: evaluated at the first estimate of the start and the propagated end,
// Phi maps the start's unobservable directions onto the end's exactly, even when the current
// start estimate (from which the mean is propagated) differs from the first estimate.
TEST(MsckfPropagation, FirstEstimateTransitionKeepsTheUnobservableDirections) {
  std::mt19937_64 rng(15);
  const ImuNoise noise;
  const ImuBuffer imu = RandomImu(&rng);
  const ImuState first = RandomState(&rng);
  Eigen::VectorXd update(kImuDim);
  update << 0.01, -0.02, 0.01, 0.05, 0.02, -0.03, 0.04, 0.01, -0.02, 0.001, 0.0, -0.001, 0.01, 0.02, 0.0;
  const ImuState current = PerturbState(first, update);  // as after an EKF update
  const StatusOr<PropagationResult> fej = PropagateImu(current, first, 0.2, imu, noise);
  ASSERT_TRUE(fej.ok());
  EXPECT_LT((fej->Phi * Nullspace(first) - Nullspace(fej->state)).norm(), 1e-9);
  // Without them (linearized at the updated start) the directions are not kept.
  const StatusOr<PropagationResult> plain = PropagateImu(current, current, 0.2, imu, noise);
  EXPECT_GT((plain->Phi * Nullspace(first) - Nullspace(plain->state)).norm(), 1e-4);
}

// A non-base camera's pose between two clones: the interpolation times the correction is the IMU's
// pose at that time (the correction is identity at the later clone and not on curved motion).
TEST(MsckfPropagation, InterpolationCorrectionGivesTheImuPoseBetweenClones) {
  std::mt19937_64 rng(16);
  const ImuNoise noise;
  const ImuBuffer imu = RandomImu(&rng);
  const ImuState start = RandomState(&rng);
  const double interval = 0.05;  // s, as between 20 Hz clones
  const StatusOr<PropagationResult> end = PropagateImu(start, start, start.t + interval, imu, noise);
  ASSERT_TRUE(end.ok()) << end.status().message();
  const Pose T1(start.q_w_b, start.p_w_b);
  const Pose T2(end->state.q_w_b, end->state.p_w_b);
  for (const double lambda : {0.3, 0.6}) {
    const double t = start.t + lambda * interval;
    const StatusOr<Pose> correction = InterpolationCorrection(start, end->state, t, imu, noise);
    ASSERT_TRUE(correction.ok()) << correction.status().message();
    const StatusOr<PropagationResult> at = PropagateImu(start, start, t, imu, noise);
    ASSERT_TRUE(at.ok());
    const Pose corrected = InterpolatePose(T1, T2, lambda, nullptr) * *correction;
    EXPECT_LT(Difference(Pose(at->state.q_w_b, at->state.p_w_b), corrected).norm(), 1e-9) << lambda;
    // The plain interpolation misses the curvature of the motion.
    EXPECT_GT(Difference(Pose(), *correction).norm(), 1e-6) << lambda;
  }
  const StatusOr<Pose> at_end = InterpolationCorrection(start, end->state, end->state.t, imu, noise);
  ASSERT_TRUE(at_end.ok());
  EXPECT_LT(Difference(Pose(), *at_end).norm(), 1e-9);
  EXPECT_FALSE(InterpolationCorrection(start, end->state, start.t, imu, noise).ok());
  EXPECT_FALSE(InterpolationCorrection(start, end->state, end->state.t + 0.01, imu, noise).ok());
}

}  // namespace
}  // namespace vio::msckf
