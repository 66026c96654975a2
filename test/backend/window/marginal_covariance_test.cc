// MarginalCovariance (the landmarks eliminated by their Schur complement) against ceres::Covariance
// (sparse QR of the whole Jacobian) on a small visual-inertial problem with the estimator's own
// factors, at perturbed states (away from the optimum), with and without a robust loss.

#include "vio/backend/marginal_covariance.h"

#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "small_vio_problem.h"

namespace vio {
namespace {

// The gauge (position and yaw, plus the scale-free directions a short window leaves) held by
// fixing the first keyframe's pose and speed-bias.
void FixFirstState(test::SmallVioProblem* p, ceres::Problem* problem) {
  problem->SetParameterBlockConstant(p->pose(0));
  problem->SetParameterBlockConstant(p->speed_bias(0));
}

std::vector<double*> InverseDepths(test::SmallVioProblem* p) {
  std::vector<double*> blocks;
  for (test::SmallVioProblem::Landmark& l : p->landmarks()) blocks.push_back(&l.rho);
  return blocks;
}

Eigen::MatrixXd CeresCovariance(ceres::Problem* problem, const double* block) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(options);
  EXPECT_TRUE(covariance.Compute(std::vector<const double*>{block}, problem));
  const int n = problem->ParameterBlockTangentSize(block);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(n, n);
  EXPECT_TRUE(covariance.GetCovarianceBlockInTangentSpace(block, block, c.data()));
  return c;
}

TEST(MarginalCovariance, MatchesCeresCovarianceAtRandomStates) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    test::SmallVioProblem p(seed, /*num_keyframes=*/5, /*landmarks_per_keyframe=*/12);
    p.Perturb(0.02, 0.01, 0.05, 0.1);
    ceres::Problem problem(test::SmallVioProblem::ProblemOptions());
    p.AddToProblem(&problem);
    FixFirstState(&p, &problem);
    for (double* block : {p.pose(p.num_keyframes() - 1), p.speed_bias(2), p.extrinsic(), p.td()}) {
      const std::optional<Eigen::MatrixXd> ours = MarginalCovariance(problem, block, InverseDepths(&p));
      ASSERT_TRUE(ours.has_value()) << "seed " << seed;
      const Eigen::MatrixXd reference = CeresCovariance(&problem, block);
      ASSERT_EQ(ours->rows(), reference.rows());
      EXPECT_LT((*ours - reference).norm(), 1e-7 * reference.norm()) << "seed " << seed << "\n"
                                                                     << *ours << "\n\n"
                                                                     << reference;
      EXPECT_EQ(*ours, ours->transpose());
    }
  }
}

TEST(MarginalCovariance, AppliesTheLossFunctionsAsCeresDoes) {
  test::SmallVioProblem p(7, 4, 10);
  p.Perturb(0.05, 0.02, 0.05, 0.3);  // residuals well into the Cauchy loss's down-weighted range
  ceres::CauchyLoss loss(1.0);
  ceres::Problem::Options options = test::SmallVioProblem::ProblemOptions();
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem robust(options);
  p.AddToProblem(&robust, &loss);
  FixFirstState(&p, &robust);
  ceres::Problem plain(test::SmallVioProblem::ProblemOptions());
  p.AddToProblem(&plain);
  FixFirstState(&p, &plain);
  const double* newest = p.pose(p.num_keyframes() - 1);
  const std::optional<Eigen::MatrixXd> ours = MarginalCovariance(robust, newest, InverseDepths(&p));
  ASSERT_TRUE(ours.has_value());
  const Eigen::MatrixXd reference = CeresCovariance(&robust, newest);
  EXPECT_LT((*ours - reference).norm(), 1e-7 * reference.norm());
  const std::optional<Eigen::MatrixXd> unweighted = MarginalCovariance(plain, newest, InverseDepths(&p));
  ASSERT_TRUE(unweighted.has_value());
  EXPECT_GT((*ours - *unweighted).norm(), 1e-3 * unweighted->norm()) << "the loss changed nothing: the test is void";
}

TEST(MarginalCovariance, RefusesAGaugeFreedomAndBadEliminations) {
  test::SmallVioProblem p(3, 4, 10);
  ceres::Problem problem(test::SmallVioProblem::ProblemOptions());
  p.AddToProblem(&problem);
  const double* newest = p.pose(p.num_keyframes() - 1);
  // Without a fixed state the position and yaw are free: no covariance, as Ceres' rank test says.
  EXPECT_FALSE(MarginalCovariance(problem, newest, InverseDepths(&p)).has_value());
  FixFirstState(&p, &problem);
  ASSERT_TRUE(MarginalCovariance(problem, newest, InverseDepths(&p)).has_value());
  // A block of tangent size 6 cannot be eliminated as a landmark; nor can the block asked for.
  EXPECT_FALSE(MarginalCovariance(problem, newest, {p.pose(1)}).has_value());
  std::vector<double*> with_td = InverseDepths(&p);
  with_td.push_back(p.td());
  EXPECT_FALSE(MarginalCovariance(problem, p.td(), with_td).has_value());
  // The extrinsic and td share residuals with the landmarks, and with each other through them:
  // eliminating td with the landmarks couples two eliminated blocks.
  EXPECT_FALSE(MarginalCovariance(problem, newest, with_td).has_value());
  // A constant block has no covariance.
  EXPECT_FALSE(MarginalCovariance(problem, p.pose(0), InverseDepths(&p)).has_value());
}

}  // namespace
}  // namespace vio
