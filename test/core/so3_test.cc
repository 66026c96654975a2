#include "vio/core/so3.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/numeric_diff.h"
#include "vio/core/draw_vector.h"

namespace vio {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Angles that exercise every branch: exact zero, the Taylor regions, the series/closed-form
// switch points (0.25 and 1.0 rad), and the neighbourhood of pi.
const std::vector<double>& TestAngles() {
  static const std::vector<double> kAngles = {0.0,        1e-12,       1e-9,        1e-6,       1e-4,
                                              1e-2,       0.25 - 1e-9, 0.25 + 1e-9, 0.5,        1.0 - 1e-9,
                                              1.0 + 1e-9, 2.0,         3.0,         kPi - 1e-3, kPi - 1e-6};
  return kAngles;
}

class So3Test : public ::testing::Test {
 protected:
  Eigen::Vector3d RandomAxis() {
    std::normal_distribution<double> normal;
    return vio::DrawVector<3>(normal, rng_).normalized();
  }
  Eigen::Quaterniond RandomRotation() {
    std::uniform_real_distribution<double> angle(0.0, kPi);
    return so3::ExpQuaternion(angle(rng_) * RandomAxis());
  }
  std::mt19937 rng_{42};
};

void ExpectMatrixNear(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected, double tol) {
  ASSERT_EQ(actual.rows(), expected.rows());
  ASSERT_EQ(actual.cols(), expected.cols());
  EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), tol) << "actual\n" << actual << "\nexpected\n" << expected;
}

TEST_F(So3Test, HatIsCrossProductAndVeeInvertsIt) {
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d a = Eigen::Vector3d::Random();
    const Eigen::Vector3d b = Eigen::Vector3d::Random();
    ExpectMatrixNear(Hat(a) * b, a.cross(b), 1e-15);
    ExpectMatrixNear(Hat(a).transpose(), -Hat(a), 0.0);
    ExpectMatrixNear(Vee(Hat(a)), a, 0.0);
  }
  // Vee keeps only the skew part of a general matrix.
  const Eigen::Vector3d a(0.1, -0.2, 0.3);
  const Eigen::Matrix3d symmetric = Eigen::Matrix3d::Random() + Eigen::Matrix3d::Random().transpose();
  ExpectMatrixNear(Vee(Hat(a) + symmetric + symmetric.transpose()), a, 1e-15);
}

TEST_F(So3Test, ExpIsARotationAndAgreesWithQuaternionAndAngleAxis) {
  for (double theta : TestAngles()) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d axis = RandomAxis();
      const Eigen::Vector3d phi = theta * axis;
      const Eigen::Matrix3d R = so3::Exp(phi);
      ExpectMatrixNear(R.transpose() * R, Eigen::Matrix3d::Identity(), 1e-14);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
      ExpectMatrixNear(so3::ExpQuaternion(phi).toRotationMatrix(), R, 1e-14);
      EXPECT_NEAR(so3::ExpQuaternion(phi).norm(), 1.0, 1e-15);
      ExpectMatrixNear(R, Eigen::AngleAxisd(theta, axis).toRotationMatrix(), 1e-14);
    }
  }
}

TEST_F(So3Test, LogInvertsExpWithRelativeAccuracyAtAllAngles) {
  for (double theta : TestAngles()) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d phi = theta * RandomAxis();
      const Eigen::Vector3d from_matrix = so3::Log(so3::Exp(phi));
      const Eigen::Vector3d from_quaternion = so3::Log(so3::ExpQuaternion(phi));
      EXPECT_LE((from_matrix - phi).norm(), 1e-14) << "theta " << theta;
      EXPECT_LE((from_quaternion - phi).norm(), 1e-14) << "theta " << theta;
      if (theta > 0.0 && theta < 1e-3) {
        EXPECT_LE((from_matrix - phi).norm() / theta, 1e-12) << "theta " << theta;
      }
    }
  }
}

TEST_F(So3Test, LogOfExactHalfTurnGivesTheAxis) {
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d axis = RandomAxis();
    // R = 2 a a^T - I is exactly a rotation by pi about a.
    const Eigen::Matrix3d R = 2.0 * axis * axis.transpose() - Eigen::Matrix3d::Identity();
    const Eigen::Vector3d phi = so3::Log(R);
    EXPECT_NEAR(phi.norm(), kPi, 1e-12);
    EXPECT_LE(phi.normalized().cross(axis).norm(), 1e-12);  // +axis and -axis are the same rotation
    ExpectMatrixNear(so3::Exp(phi), R, 1e-12);

    const Eigen::Vector3d phi_exp = so3::Log(so3::Exp(kPi * axis));
    EXPECT_NEAR(phi_exp.norm(), kPi, 1e-12);
    EXPECT_LE(phi_exp.normalized().cross(axis).norm(), 1e-12);
  }
  // Axis-aligned half turns hit the degenerate branches of the matrix-to-quaternion conversion.
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k);
    const Eigen::Vector3d phi = so3::Log(Eigen::Matrix3d(2.0 * axis * axis.transpose() - Eigen::Matrix3d::Identity()));
    EXPECT_NEAR(phi.norm(), kPi, 1e-15);
    EXPECT_NEAR(std::abs(phi[k]), kPi, 1e-15);
  }
}

TEST_F(So3Test, LogPicksTheShortAngleForEitherQuaternionSign) {
  for (int i = 0; i < 50; ++i) {
    const Eigen::Quaterniond q = RandomRotation();
    Eigen::Quaterniond minus_q = q;
    minus_q.coeffs() = -q.coeffs();
    ExpectMatrixNear(so3::Log(minus_q), so3::Log(q), 1e-14);
    EXPECT_LE(so3::Log(q).norm(), kPi + 1e-15);
    // Log does not depend on the quaternion's scale.
    Eigen::Quaterniond scaled = q;
    scaled.coeffs() *= 3.0;
    ExpectMatrixNear(so3::Log(scaled), so3::Log(q), 1e-14);
  }
}

TEST_F(So3Test, JacobiansMatchNumericDifferentiation) {
  for (double theta : TestAngles()) {
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector3d phi = theta * RandomAxis();
      const Eigen::Matrix3d R = so3::Exp(phi);
      // Exp(phi + d) = Exp(phi) Exp(Jr d)  and  Exp(phi + d) = Exp(Jl d) Exp(phi).
      const auto right = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
        return so3::Log(R.transpose() * so3::Exp(phi + d));
      };
      const auto left = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
        return so3::Log(so3::Exp(phi + d) * R.transpose());
      };
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
      ExpectMatrixNear(so3::RightJacobian(phi), test::NumericJacobian(right, zero), 1e-8);
      ExpectMatrixNear(so3::LeftJacobian(phi), test::NumericJacobian(left, zero), 1e-8);
      // Log(R Exp(d)) = phi + Jr^-1 d: the inverse is the Jacobian of Log.
      const auto log_right = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return so3::Log(R * so3::Exp(d)); };
      const auto log_left = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return so3::Log(so3::Exp(d) * R); };
      if (theta < 3.0) {  // away from pi, where Log(R Exp(d)) would wrap around for some d
        ExpectMatrixNear(so3::RightJacobianInverse(phi), test::NumericJacobian(log_right, zero), 1e-8);
        ExpectMatrixNear(so3::LeftJacobianInverse(phi), test::NumericJacobian(log_left, zero), 1e-8);
      }
    }
  }
}

TEST_F(So3Test, JacobianIdentities) {
  for (double theta : TestAngles()) {
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector3d phi = theta * RandomAxis();
      const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
      ExpectMatrixNear(so3::RightJacobian(phi) * so3::RightJacobianInverse(phi), I, 1e-13);
      ExpectMatrixNear(so3::LeftJacobian(phi) * so3::LeftJacobianInverse(phi), I, 1e-13);
      ExpectMatrixNear(so3::LeftJacobian(phi), so3::RightJacobian(-phi), 1e-15);
      ExpectMatrixNear(so3::LeftJacobian(phi), so3::RightJacobian(phi).transpose(), 1e-15);
      ExpectMatrixNear(so3::LeftJacobianInverse(phi), so3::RightJacobianInverse(-phi), 1e-15);
      ExpectMatrixNear(so3::LeftJacobian(phi), so3::Exp(phi) * so3::RightJacobian(phi), 1e-14);
      ExpectMatrixNear(so3::RightJacobian(phi) * phi, phi, 1e-14);  // the axis is invariant
    }
  }
  // Jacobians at a half turn are finite and invertible.
  const Eigen::Vector3d half_turn = kPi * RandomAxis();
  ExpectMatrixNear(so3::RightJacobian(half_turn) * so3::RightJacobianInverse(half_turn), Eigen::Matrix3d::Identity(),
                   1e-13);
}

TEST_F(So3Test, JacobiansAreContinuousAcrossSeriesSwitchPoints) {
  for (double switch_angle : {0.25, 1.0}) {
    const Eigen::Vector3d axis = RandomAxis();
    // Adjacent doubles: any jump beyond rounding is a mismatch between series and closed form.
    const Eigen::Vector3d below = std::nextafter(switch_angle, 0.0) * axis;
    const Eigen::Vector3d above = std::nextafter(switch_angle, 2.0) * axis;
    ExpectMatrixNear(so3::RightJacobian(below), so3::RightJacobian(above), 1e-14);
    ExpectMatrixNear(so3::RightJacobianInverse(below), so3::RightJacobianInverse(above), 1e-14);
    ExpectMatrixNear(so3::Exp(below), so3::Exp(above), 1e-14);
  }
}

TEST_F(So3Test, AngularDistanceIsTheRelativeAngle) {
  for (double theta : TestAngles()) {
    for (int i = 0; i < 10; ++i) {
      const Eigen::Quaterniond a = RandomRotation();
      const Eigen::Quaterniond b = a * so3::ExpQuaternion(theta * RandomAxis());
      EXPECT_NEAR(so3::AngularDistance(a, b), theta, 1e-12 + 1e-12 * theta);
      EXPECT_NEAR(so3::AngularDistance(b, a), theta, 1e-12 + 1e-12 * theta);
      Eigen::Quaterniond minus_b = b;
      minus_b.coeffs() = -b.coeffs();
      EXPECT_NEAR(so3::AngularDistance(a, minus_b), theta, 1e-12 + 1e-12 * theta);
    }
  }
}

}  // namespace
}  // namespace vio
