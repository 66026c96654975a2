// The MSCKF update's linear algebra: the chi-square quantile, the feature's null-space
// projection, the QR compression and the triangulation.

#include <random>

#include <gtest/gtest.h>
#include <Eigen/QR>

#include "vio/core/so3.h"
#include "vio/msckf/triangulation.h"
#include "vio/msckf/update.h"

namespace vio::msckf {
namespace {

TEST(MsckfUpdate, ChiSquareQuantileMatchesTables) {
  // Standard tables (e.g. NIST/SEMATECH) at 95 % and 99 %.
  EXPECT_NEAR(ChiSquareQuantile(0.95, 1), 3.841, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 2), 5.991, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 10), 18.307, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 100), 124.342, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 5), 15.086, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 6), 1.237, 1e-3);
}

TEST(MsckfUpdate, ProjectionRemovesTheFeatureAndKeepsTheNoiseIsotropic) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const int rows = 12;
  Eigen::MatrixXd H_f(rows, 3), H_x(rows, 7);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < 3; ++j) H_f(i, j) = n(rng);
    for (int j = 0; j < 7; ++j) H_x(i, j) = n(rng);
  }
  const Eigen::Vector3d dp_f(0.3, -0.2, 0.5);
  Eigen::VectorXd dx(7);
  dx << 1, 2, 3, 4, 5, 6, 7;
  Eigen::VectorXd r = H_x * dx + H_f * dp_f;
  Eigen::MatrixXd H = H_x;
  ProjectOutFeature(H_f, &H, &r);
  ASSERT_EQ(H.rows(), rows - 3);
  // The projected residual no longer depends on the feature: it is explained by dx alone.
  EXPECT_LT((H * dx - r).norm(), 1e-10);
  // The projection is a row-orthonormal N^T: projecting H_f itself leaves zero.
  Eigen::MatrixXd Hf_copy = H_f;
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(rows);
  ProjectOutFeature(H_f, &Hf_copy, &zero);
  EXPECT_LT(Hf_copy.norm(), 1e-10);
}

TEST(MsckfUpdate, CompressionKeepsTheInformation) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd H(40, 9);
  Eigen::VectorXd r(40);
  for (int i = 0; i < 40; ++i) {
    r[i] = n(rng);
    for (int j = 0; j < 9; ++j) H(i, j) = n(rng);
  }
  Eigen::MatrixXd Hc = H;
  Eigen::VectorXd rc = r;
  CompressMeasurement(&Hc, &rc);
  ASSERT_EQ(Hc.rows(), 9);
  EXPECT_LT((Hc.transpose() * Hc - H.transpose() * H).norm(), 1e-10);
  EXPECT_LT((Hc.transpose() * rc - H.transpose() * r).norm(), 1e-10);
  // The same EKF update either way.
  const Eigen::MatrixXd P0 = Eigen::MatrixXd::Identity(9, 9) * 0.5;
  Eigen::MatrixXd P1 = P0, P2 = P0;
  const Eigen::VectorXd dx1 = EkfUpdate(H, r, 0.7, &P1);
  const Eigen::VectorXd dx2 = EkfUpdate(Hc, rc, 0.7, &P2);
  EXPECT_LT((dx1 - dx2).norm(), 1e-10);
  EXPECT_LT((P1 - P2).norm(), 1e-10);
}

TEST(MsckfUpdate, TriangulationRecoversAPointFromExactPixels) {
  Eigen::VectorXd params(8);
  params << 458.6, 457.3, 367.2, 248.4, -0.28, 0.074, 0.0002, 1.8e-5;
  const std::unique_ptr<CameraModel> camera =
      std::move(CameraModel::Create(CameraModelType::kPinholeRadtan, 752, 480, params)).value();
  const Eigen::Vector3d p_w(0.4, -0.3, 4.0);
  std::vector<TriangulationView> views;
  for (int k = 0; k < 6; ++k) {
    const Pose T_w_c(so3::ExpQuaternion(Eigen::Vector3d(0.01 * k, -0.02 * k, 0.005 * k)),
                     Eigen::Vector3d(0.08 * k, 0.02 * k, -0.01 * k));
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera->Project(T_w_c.Inverse() * p_w, &uv));
    views.push_back({T_w_c, camera.get(), uv});
  }
  const std::optional<Eigen::Vector3d> p = Triangulate(views, TriangulationOptions());
  ASSERT_TRUE(p.has_value());
  EXPECT_LT((*p - p_w).norm(), 1e-6);
  // A single view, or views from one centre, cannot be triangulated.
  std::vector<TriangulationView> one = {views[0]};
  EXPECT_FALSE(Triangulate(one, TriangulationOptions()).has_value());
  std::vector<TriangulationView> same = {views[0], views[0], views[0]};
  EXPECT_FALSE(Triangulate(same, TriangulationOptions()).has_value());
}

}  // namespace
}  // namespace vio::msckf
