#include "vio/core/se3.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/numeric_diff.h"
#include "vio/core/draw_vector.h"
#include "vio/core/so3.h"

namespace vio {
namespace {

constexpr double kPi = 3.14159265358979323846;

const std::vector<double>& TestAngles() {
  static const std::vector<double> kAngles = {0.0, 1e-12,      1e-9,       1e-6, 1e-4, 1e-2,
                                              0.5, 1.0 - 1e-9, 1.0 + 1e-9, 2.0,  3.0,  kPi - 1e-6};
  return kAngles;
}

void ExpectMatrixNear(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected, double tol) {
  ASSERT_EQ(actual.rows(), expected.rows());
  ASSERT_EQ(actual.cols(), expected.cols());
  EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), tol) << "actual\n" << actual << "\nexpected\n" << expected;
}

class Se3Test : public ::testing::Test {
 protected:
  Eigen::Vector3d RandomAxis() {
    std::normal_distribution<double> normal;
    return vio::DrawVector<3>(normal, rng_).normalized();
  }
  Vector6d RandomTangent(double theta) {
    std::uniform_real_distribution<double> uniform(-2.0, 2.0);
    Vector6d xi;
    xi << uniform(rng_), uniform(rng_), uniform(rng_), theta * RandomAxis();
    return xi;
  }
  Pose RandomPose() {
    std::uniform_real_distribution<double> angle(0.0, kPi);
    return se3::Exp(RandomTangent(angle(rng_)));
  }
  std::mt19937 rng_{7};
};

TEST_F(Se3Test, PoseMatrixRoundTripAndComposition) {
  for (int i = 0; i < 50; ++i) {
    const Pose a = RandomPose();
    const Pose b = RandomPose();
    const Eigen::Vector3d point = Eigen::Vector3d::Random();
    const Pose a_again = Pose::FromMatrix(a.Matrix());
    ExpectMatrixNear(a_again.Matrix(), a.Matrix(), 1e-15);
    ExpectMatrixNear((a * b).Matrix(), a.Matrix() * b.Matrix(), 1e-14);
    ExpectMatrixNear(a.Inverse().Matrix(), a.Matrix().inverse(), 1e-14);
    ExpectMatrixNear(a * point, (a.Matrix() * point.homogeneous()).head<3>(), 1e-14);
    EXPECT_DOUBLE_EQ(a.Matrix()(3, 3), 1.0);
    ExpectMatrixNear(a.Matrix().bottomLeftCorner<1, 3>(), Eigen::RowVector3d::Zero(), 0.0);
  }
}

TEST_F(Se3Test, HatVeeAndExpMatchTheMatrixExponential) {
  for (double theta : TestAngles()) {
    for (int i = 0; i < 10; ++i) {
      const Vector6d xi = RandomTangent(theta);
      ExpectMatrixNear(se3::Vee(se3::Hat(xi)), xi, 0.0);
      const Eigen::Matrix4d reference = se3::Hat(xi).exp();
      ExpectMatrixNear(se3::Exp(xi).Matrix(), reference, 1e-12);
    }
  }
}

TEST_F(Se3Test, LogInvertsExp) {
  for (double theta : TestAngles()) {
    for (int i = 0; i < 20; ++i) {
      const Vector6d xi = RandomTangent(theta);
      ExpectMatrixNear(se3::Log(se3::Exp(xi)), xi, 1e-13);
    }
  }
  for (int i = 0; i < 20; ++i) {
    const Pose T = RandomPose();
    ExpectMatrixNear(se3::Exp(se3::Log(T)).Matrix(), T.Matrix(), 1e-13);
  }
}

TEST_F(Se3Test, AdjointConjugatesTheExponential) {
  for (int i = 0; i < 50; ++i) {
    const Pose T = RandomPose();
    const Vector6d xi = RandomTangent(1.3);
    ExpectMatrixNear((T * se3::Exp(xi) * T.Inverse()).Matrix(), se3::Exp(T.Adjoint() * xi).Matrix(), 1e-13);
    ExpectMatrixNear(T.Adjoint().inverse(), T.Inverse().Adjoint(), 1e-13);
    // Ad(T) xi^ Ad(T)^-1 as 4x4 matrices.
    ExpectMatrixNear(se3::Hat(T.Adjoint() * xi), T.Matrix() * se3::Hat(xi) * T.Matrix().inverse(), 1e-13);
  }
}

TEST_F(Se3Test, JacobiansMatchNumericDifferentiation) {
  for (double theta : TestAngles()) {
    for (int i = 0; i < 10; ++i) {
      const Vector6d xi = RandomTangent(theta);
      const Pose T = se3::Exp(xi);
      const auto to6 = [](const Eigen::VectorXd& d) { return Vector6d(d); };
      // Exp(xi + d) = Exp(Jl d) Exp(xi) = Exp(xi) Exp(Jr d).
      const auto left = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
        return se3::Log(se3::Exp(xi + to6(d)) * T.Inverse());
      };
      const auto right = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
        return se3::Log(T.Inverse() * se3::Exp(xi + to6(d)));
      };
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
      ExpectMatrixNear(se3::LeftJacobian(xi), test::NumericJacobian(left, zero), 1e-7);
      ExpectMatrixNear(se3::RightJacobian(xi), test::NumericJacobian(right, zero), 1e-7);
      if (theta < 3.0) {  // Log(Exp(d) T) wraps around near pi
        const auto log_left = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return se3::Log(se3::Exp(to6(d)) * T);
        };
        const auto log_right = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return se3::Log(T * se3::Exp(to6(d)));
        };
        ExpectMatrixNear(se3::LeftJacobianInverse(xi), test::NumericJacobian(log_left, zero), 1e-7);
        ExpectMatrixNear(se3::RightJacobianInverse(xi), test::NumericJacobian(log_right, zero), 1e-7);
      }
    }
  }
}

TEST_F(Se3Test, JacobianIdentities) {
  for (double theta : TestAngles()) {
    for (int i = 0; i < 10; ++i) {
      const Vector6d xi = RandomTangent(theta);
      const Matrix6d I = Matrix6d::Identity();
      ExpectMatrixNear(se3::LeftJacobian(xi) * se3::LeftJacobianInverse(xi), I, 1e-12);
      ExpectMatrixNear(se3::RightJacobian(xi) * se3::RightJacobianInverse(xi), I, 1e-12);
      ExpectMatrixNear(se3::LeftJacobian(xi), se3::RightJacobian(-xi), 1e-15);
      ExpectMatrixNear(se3::LeftJacobian(xi), se3::Exp(xi).Adjoint() * se3::RightJacobian(xi), 1e-12);
    }
  }
  // Continuity across the switch from series to closed form in Barfoot's Q.
  Vector6d below = RandomTangent(1.0);
  Vector6d above = below;
  below.tail<3>() *= std::nextafter(1.0, 0.0) / below.tail<3>().norm();
  above.tail<3>() *= std::nextafter(1.0, 2.0) / above.tail<3>().norm();
  ExpectMatrixNear(se3::LeftJacobian(below), se3::LeftJacobian(above), 1e-13);
}

TEST_F(Se3Test, InterpolationHitsEndpointsAndFollowsTheGeodesic) {
  for (int i = 0; i < 50; ++i) {
    const Pose a = RandomPose();
    const Pose b = RandomPose();
    ExpectMatrixNear(se3::InterpolateSo3xR3(a, b, 0.0).Matrix(), a.Matrix(), 1e-14);
    ExpectMatrixNear(se3::InterpolateSo3xR3(a, b, 1.0).Matrix(), b.Matrix(), 1e-13);

    const double total = so3::AngularDistance(a.q(), b.q());
    for (double alpha : {0.1, 0.5, 0.73}) {
      const Pose m = se3::InterpolateSo3xR3(a, b, alpha);
      // Constant angular velocity: the angle splits in proportion alpha : 1 - alpha.
      EXPECT_NEAR(so3::AngularDistance(a.q(), m.q()), alpha * total, 1e-12);
      EXPECT_NEAR(so3::AngularDistance(m.q(), b.q()), (1.0 - alpha) * total, 1e-12);
      ExpectMatrixNear(m.p(), a.p() + alpha * (b.p() - a.p()), 1e-14);
    }
    // mc-VINS eq. 20 in its own (JPL, R_I_G) form gives the same rotation.
    const double alpha = 0.37;
    const Eigen::Matrix3d R_b_w = b.R().transpose();
    const Eigen::Matrix3d R_a_w = a.R().transpose();
    const Eigen::Matrix3d R_m_w = so3::Exp(alpha * so3::Log(Eigen::Matrix3d(R_b_w * R_a_w.transpose()))) * R_a_w;
    ExpectMatrixNear(se3::InterpolateSo3xR3(a, b, alpha).R(), R_m_w.transpose(), 1e-12);
  }
}

TEST_F(Se3Test, InterpolationOfAConstantRateMotion) {
  const Pose a = RandomPose();
  const Eigen::Vector3d omega = 0.8 * RandomAxis();
  const Eigen::Vector3d velocity(0.3, -1.2, 0.5);
  const Pose b(a.q() * so3::ExpQuaternion(omega), a.p() + velocity);
  for (double alpha = 0.0; alpha <= 1.0; alpha += 0.125) {
    const Pose m = se3::InterpolateSo3xR3(a, b, alpha);
    EXPECT_LE(so3::AngularDistance(m.q(), a.q() * so3::ExpQuaternion(alpha * omega)), 1e-13);
    ExpectMatrixNear(m.p(), a.p() + alpha * velocity, 1e-14);
  }
}

}  // namespace
}  // namespace vio
