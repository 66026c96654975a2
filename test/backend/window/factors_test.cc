// Analytic Jacobians of every factor against tangent-space central differences at random states,
// and residuals that vanish at consistent states.

#include <memory>
#include <random>

#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include "factor_test_util.h"
#include "jacobian_check.h"
#include "vio/backend/imu_factor.h"
#include "vio/backend/parameter_blocks.h"
#include "vio/backend/pose_manifold.h"
#include "vio/backend/reprojection_factor_feature_velocity.h"
#include "vio/backend/reprojection_factor_imu_interp.h"

namespace vio {
namespace {

using test::JacobiansMatchNumeric;
using test::RandomPose;
using test::RandomVector;

// A deliberately wrong Jacobian (d(x^2)/dx reported as x): the checker must reject it.
class WrongJacobianCost final : public ceres::SizedCostFunction<1, 1> {
 public:
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double x = parameters[0][0];
    residuals[0] = x * x;
    if (jacobians != nullptr && jacobians[0] != nullptr) jacobians[0][0] = x;
    return true;
  }
};

TEST(JacobianCheck, RejectsAWrongJacobian) {
  const WrongJacobianCost cost;
  double x = 1.3;
  EXPECT_FALSE(JacobiansMatchNumeric(cost, {&x}, {nullptr}));
}

class ImuFactorTest : public ::testing::Test {
 protected:
  std::mt19937 rng_{42};
  PoseManifold pose_manifold_;
};

TEST_F(ImuFactorTest, JacobiansMatchNumericAtRandomStates) {
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d bg0 = RandomVector(rng_, 0.01), ba0 = RandomVector(rng_, 0.1);
    const double dt = 0.05 + 0.05 * (trial % 4);
    ImuFactor factor(test::RandomPreintegration(rng_, 1.0, 1.0 + dt, bg0, ba0));
    PoseBlock pose_i = ToPoseBlock(RandomPose(rng_, 1.0, 2.0));
    PoseBlock pose_j = ToPoseBlock(RandomPose(rng_, 1.0, 2.0));
    // Biases away from the linearization point so that the first-order correction is exercised.
    SpeedBiasBlock sb_i =
        test::MakeSpeedBias(RandomVector(rng_, 1.0), bg0 + RandomVector(rng_, 0.02), ba0 + RandomVector(rng_, 0.2));
    SpeedBiasBlock sb_j =
        test::MakeSpeedBias(RandomVector(rng_, 1.0), RandomVector(rng_, 0.02), RandomVector(rng_, 0.2));
    EXPECT_TRUE(JacobiansMatchNumeric(factor, {pose_i.data(), sb_i.data(), pose_j.data(), sb_j.data()},
                                      {&pose_manifold_, nullptr, &pose_manifold_, nullptr}))
        << "trial " << trial;
  }
}

TEST_F(ImuFactorTest, ResidualVanishesAtThePredictedState) {
  const Eigen::Vector3d bg0 = RandomVector(rng_, 0.01), ba0 = RandomVector(rng_, 0.1);
  const auto pre = test::RandomPreintegration(rng_, 0.0, 0.1, bg0, ba0);
  const ImuFactor factor(pre);
  NavState state_i;
  state_i.q_w_b = so3::ExpQuaternion(RandomVector(rng_, 1.0));
  state_i.p_w_b = RandomVector(rng_, 2.0);
  state_i.v_w_b = RandomVector(rng_, 1.0);
  const Eigen::Vector3d bg = bg0 + RandomVector(rng_, 0.005), ba = ba0 + RandomVector(rng_, 0.05);
  const NavState state_j = pre->Predict(state_i, bg, ba, GravityWorld());
  PoseBlock pose_i = ToPoseBlock(Pose(state_i.q_w_b, state_i.p_w_b));
  PoseBlock pose_j = ToPoseBlock(Pose(state_j.q_w_b, state_j.p_w_b));
  SpeedBiasBlock sb_i = test::MakeSpeedBias(state_i.v_w_b, bg, ba);
  SpeedBiasBlock sb_j = test::MakeSpeedBias(state_j.v_w_b, bg, ba);
  const double* parameters[] = {pose_i.data(), sb_i.data(), pose_j.data(), sb_j.data()};
  Eigen::Matrix<double, 15, 1> residual;
  ASSERT_TRUE(factor.Evaluate(parameters, residual.data(), nullptr));
  EXPECT_LT(residual.norm(), 1e-6) << residual.transpose();

  // A 1 cm position error is many sigmas of a 0.1 s preintegration: the whitening is not trivial.
  pose_j[0] += 0.01;
  ASSERT_TRUE(factor.Evaluate(parameters, residual.data(), nullptr));
  EXPECT_GT(residual.norm(), 10.0);
}

TEST_F(ImuFactorTest, WhiteningMatchesTheCovariance) {
  const auto pre = test::RandomPreintegration(rng_, 0.0, 0.2, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const ImuFactor factor(pre);
  const Matrix15d product = factor.sqrt_information().transpose() * factor.sqrt_information() * pre->covariance();
  EXPECT_LT((product - Matrix15d::Identity()).cwiseAbs().maxCoeff(), 1e-6);
}

VelocityObservation RandomVelocityObservation(std::mt19937& rng, const Eigen::Vector2d& uv) {
  VelocityObservation obs;
  obs.uv = uv;
  obs.velocity = RandomVector(rng, 0.5).head<2>();
  obs.td_ref = RandomVector(rng, 0.03).x();
  return obs;
}

constexpr double kSqrtInformation = 460.0 / 1.5;  // focal length / pixel sigma

class ReprojectionFactorTest : public ::testing::Test {
 protected:
  std::vector<const ceres::Manifold*> Manifolds() const {
    return {&pose_manifold_, &pose_manifold_, &pose_manifold_, nullptr, nullptr};
  }
  std::mt19937 rng_{7};
  PoseManifold pose_manifold_;
};

TEST_F(ReprojectionFactorTest, ImuInterpJacobiansMatchNumericAtRandomStates) {
  for (int trial = 0; trial < 30; ++trial) {
    test::ReprojectionScene s = test::RandomReprojectionScene(rng_);
    const InterpolatedObservation host = test::RandomInterpolatedObservation(rng_, s.uv_host);
    const InterpolatedObservation target =
        test::RandomInterpolatedObservation(rng_, Eigen::Vector2d(RandomVector(rng_, 0.3).head<2>()));
    const ReprojectionFactorImuInterp factor(host, target, kSqrtInformation);
    EXPECT_TRUE(JacobiansMatchNumeric(factor, s.Parameters(), Manifolds())) << "trial " << trial;
  }
}

TEST_F(ReprojectionFactorTest, FeatureVelocityJacobiansMatchNumericAtRandomStates) {
  for (int trial = 0; trial < 30; ++trial) {
    test::ReprojectionScene s = test::RandomReprojectionScene(rng_);
    const VelocityObservation host = RandomVelocityObservation(rng_, s.uv_host);
    const VelocityObservation target =
        RandomVelocityObservation(rng_, Eigen::Vector2d(RandomVector(rng_, 0.3).head<2>()));
    const ReprojectionFactorFeatureVelocity factor(host, target, kSqrtInformation);
    EXPECT_TRUE(JacobiansMatchNumeric(factor, s.Parameters(), Manifolds())) << "trial " << trial;
  }
}

// Body pose at the exposure instant, computed independently of the factor with vio::Pose.
Pose PoseAtExposure(const PoseBlock& state, const InterpolatedObservation& obs, double td) {
  const Pose T_w_b = FromPoseBlock(state.data());
  const double shift = td - obs.td_ref;
  return Pose(T_w_b.q() * so3::ExpQuaternion(obs.angular_rate_b * shift),
              T_w_b.p() + T_w_b.q() * obs.velocity_b * shift);
}

Eigen::Vector2d ProjectNormalized(const Eigen::Vector3d& p_c) { return p_c.head<2>() / p_c.z(); }

TEST_F(ReprojectionFactorTest, ImuInterpResidualVanishesWhenTheImageIsExposedAtTd) {
  test::ReprojectionScene s = test::RandomReprojectionScene(rng_);
  const InterpolatedObservation host = test::RandomInterpolatedObservation(rng_, s.uv_host);
  InterpolatedObservation target = test::RandomInterpolatedObservation(rng_, Eigen::Vector2d::Zero());
  const Pose T_b_c = FromPoseBlock(s.extrinsic.data());
  const Eigen::Vector3d p_w = PoseAtExposure(s.host, host, s.td) * T_b_c * (s.uv_host.homogeneous() / s.rho);
  target.uv = ProjectNormalized((PoseAtExposure(s.target, target, s.td) * T_b_c).Inverse() * p_w);
  const ReprojectionFactorImuInterp factor(host, target, kSqrtInformation);
  Eigen::Vector2d residual;
  const std::vector<double*> parameters = s.Parameters();
  ASSERT_TRUE(factor.Evaluate(parameters.data(), residual.data(), nullptr));
  EXPECT_LT(residual.norm(), 1e-9);
  // One millisecond of td error moves the prediction: td is observable through the factor.
  s.td += 1e-3;
  ASSERT_TRUE(factor.Evaluate(parameters.data(), residual.data(), nullptr));
  EXPECT_GT(residual.norm(), 1e-3);
}

TEST_F(ReprojectionFactorTest, FeatureVelocityResidualVanishesWhenFeaturesMoveDuringTheOffset) {
  test::ReprojectionScene s = test::RandomReprojectionScene(rng_);
  // Where the landmark projects at the state instants (the poses in the blocks).
  const Pose T_b_c = FromPoseBlock(s.extrinsic.data());
  const Pose T_w_ch = FromPoseBlock(s.host.data()) * T_b_c;
  const Pose T_w_ct = FromPoseBlock(s.target.data()) * T_b_c;
  const Eigen::Vector3d p_w = T_w_ch * (s.uv_host.homogeneous() / s.rho);
  const Eigen::Vector2d uv_target_at_state = ProjectNormalized(T_w_ct.Inverse() * p_w);
  // The images are exposed td - td_ref later, when the features have moved along their velocity.
  VelocityObservation host = RandomVelocityObservation(rng_, Eigen::Vector2d::Zero());
  VelocityObservation target = RandomVelocityObservation(rng_, Eigen::Vector2d::Zero());
  host.uv = s.uv_host + (s.td - host.td_ref) * host.velocity;
  target.uv = uv_target_at_state + (s.td - target.td_ref) * target.velocity;
  const ReprojectionFactorFeatureVelocity factor(host, target, kSqrtInformation);
  Eigen::Vector2d residual;
  const std::vector<double*> parameters = s.Parameters();
  ASSERT_TRUE(factor.Evaluate(parameters.data(), residual.data(), nullptr));
  EXPECT_LT(residual.norm(), 1e-9);
  s.td += 1e-3;
  ASSERT_TRUE(factor.Evaluate(parameters.data(), residual.data(), nullptr));
  EXPECT_GT(residual.norm(), 1e-4);
}

}  // namespace
}  // namespace vio
