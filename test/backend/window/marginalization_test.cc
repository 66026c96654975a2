// Marginalization: the prior left by the Schur complement gives the same estimate and marginal
// covariance as the full problem, keeps the 4-DoF gauge of VIO unobservable, and its factor's
// Jacobians match numeric differentiation.

#include "vio/backend/marginalization.h"

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include "factor_test_util.h"
#include "jacobian_check.h"
#include "small_vio_problem.h"
#include "vio/backend/linear_prior.h"
#include "vio/backend/marginalization_factor.h"
#include "vio/backend/pose_manifold.h"
#include "vio/core/draw_vector.h"
#include "vio/core/so3.h"

namespace vio {
namespace {

using test::RandomVector;

ceres::Solver::Options TightSolverOptions() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  options.num_threads = 1;
  // Nearly undamped Levenberg-Marquardt (Gauss-Newton): a linear problem is solved in one step,
  // and the comparisons below are not limited by the damping's slow final convergence.
  options.initial_trust_region_radius = 1e14;
  return options;
}

void Solve(ceres::Problem* problem) {
  ceres::Solver::Summary summary;
  ceres::Solve(TightSolverOptions(), problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
}

void AddPrior(ceres::Problem* problem, const LinearPrior& prior) {
  auto* factor = new MarginalizationFactor(std::make_shared<const LinearPrior>(prior));
  problem->AddResidualBlock(factor, nullptr, factor->ParameterBlocks());
}

// r = A x_a + B x_b - c on two 3-vectors (or A x_a - c on one): linear, so marginalization at any
// linearization point is exact.
class LinearCost final : public ceres::CostFunction {
 public:
  LinearCost(std::vector<Eigen::Matrix3d> A, Eigen::Vector3d c) : A_(std::move(A)), c_(std::move(c)) {
    set_num_residuals(3);
    for (size_t i = 0; i < A_.size(); ++i) mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    Eigen::Vector3d r = -c_;
    for (size_t i = 0; i < A_.size(); ++i) {
      r += A_[i] * Eigen::Map<const Eigen::Vector3d>(parameters[i]);
      if (jacobians != nullptr && jacobians[i] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[i]} = A_[i];
      }
    }
    Eigen::Map<Eigen::Vector3d>{residuals} = r;
    return true;
  }

 private:
  std::vector<Eigen::Matrix3d> A_;
  Eigen::Vector3d c_;
};

// Couples a 3-vector and a quaternion block, for the unsupported-manifold check.
struct QuaternionNormCost {
  template <typename T>
  bool operator()(const T* a, const T* q, T* r) const {
    r[0] = a[0] + q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    return true;
  }
};

TEST(Marginalization, LinearChainMarginalizedAwayFromOptimumMatchesFullSolve) {
  std::mt19937 rng(3);
  constexpr int kBlocks = 6;
  std::vector<Eigen::Vector3d> full(kBlocks), reduced(kBlocks);
  for (int i = 0; i < kBlocks; ++i) full[i] = reduced[i] = RandomVector(rng, 5.0);
  // Well-conditioned factors (a rotation times singular values in [0.5, 2]): the solves are then
  // accurate to ~1e-13 for any draw, so the 1e-9 bound below measures the prior alone. (With raw
  // random matrices some draws made the chain ill-conditioned: the ones clang and aarch64 GCC made,
  // before vio::DrawVector fixed the order of the draws, left the solve itself 4e-6 and 5e-9 off.)
  std::uniform_real_distribution<double> singular_value(0.5, 2.0);
  auto random_matrix = [&rng, &singular_value]() {
    const Eigen::Vector3d s = vio::DrawVector<3>(singular_value, rng);
    return Eigen::Matrix3d(so3::Exp(RandomVector(rng, 2.0)) * s.asDiagonal());
  };
  std::vector<std::vector<Eigen::Matrix3d>> As;
  std::vector<Eigen::Vector3d> cs;
  As.push_back({random_matrix()});
  cs.push_back(RandomVector(rng, 1.0));
  for (int i = 1; i < kBlocks; ++i) {
    As.push_back({random_matrix(), random_matrix()});
    cs.push_back(RandomVector(rng, 1.0));
  }
  // Also a factor linking the first block to the fourth: the prior must couple blocks 2 and 3.
  As.push_back({random_matrix(), random_matrix()});
  cs.push_back(RandomVector(rng, 1.0));

  auto build = [&](std::vector<Eigen::Vector3d>& x, ceres::Problem* problem) {
    problem->AddResidualBlock(new LinearCost(As[0], cs[0]), nullptr, x[0].data());
    for (int i = 1; i < kBlocks; ++i) {
      problem->AddResidualBlock(new LinearCost(As[i], cs[i]), nullptr, x[i - 1].data(), x[i].data());
    }
    problem->AddResidualBlock(new LinearCost(As.back(), cs.back()), nullptr, x[0].data(), x[3].data());
  };
  ceres::Problem full_problem, reduced_problem;
  build(full, &full_problem);
  build(reduced, &reduced_problem);
  Solve(&full_problem);

  // Marginalize the first two blocks at the (far from optimal) initial values.
  StatusOr<LinearPrior> prior = Marginalize(reduced_problem, {reduced[0].data(), reduced[1].data()});
  ASSERT_TRUE(prior.ok()) << prior.status().message();
  ASSERT_EQ(prior->blocks().size(), 2u);  // blocks 2 and 3
  reduced_problem.RemoveParameterBlock(reduced[0].data());
  reduced_problem.RemoveParameterBlock(reduced[1].data());
  AddPrior(&reduced_problem, *prior);
  Solve(&reduced_problem);
  for (int i = 2; i < kBlocks; ++i) EXPECT_LT((reduced[i] - full[i]).norm(), 1e-9) << "block " << i;
}

// Anchors the gauge of a VIO problem: a strong prior on the first pose, a weak one on its biases.
void AddAnchorPriors(test::SmallVioProblem* vio, ceres::Problem* problem) {
  PriorBlock pose_block{vio->pose(0), PriorBlockType::kPose, Eigen::Map<const PoseBlock>(vio->pose(0))};
  StatusOr<LinearPrior> pose_prior =
      LinearPrior::Create({pose_block}, 1e3 * Eigen::MatrixXd::Identity(6, 6), Eigen::VectorXd::Zero(6));
  ASSERT_TRUE(pose_prior.ok()) << pose_prior.status().message();
  AddPrior(problem, *pose_prior);
  PriorBlock bias_block{vio->speed_bias(0), PriorBlockType::kEuclidean,
                        Eigen::Map<const SpeedBiasBlock>(vio->speed_bias(0))};
  Eigen::MatrixXd bias_sqrt_info = Eigen::MatrixXd::Zero(6, 9);
  bias_sqrt_info.block(0, 3, 3, 3) = Eigen::Matrix3d::Identity() / 0.01;
  bias_sqrt_info.block(3, 6, 3, 3) = Eigen::Matrix3d::Identity() / 0.1;
  StatusOr<LinearPrior> bias_prior = LinearPrior::Create({bias_block}, bias_sqrt_info, Eigen::VectorXd::Zero(6));
  ASSERT_TRUE(bias_prior.ok()) << bias_prior.status().message();
  AddPrior(problem, *bias_prior);
}

// The blocks that dropping keyframe k removes: its state and the landmarks it hosts.
std::vector<double*> KeyframeBlocks(test::SmallVioProblem* vio, int k) {
  std::vector<double*> dropped = {vio->pose(k), vio->speed_bias(k)};
  for (auto& l : vio->landmarks()) {
    if (l.host == k) dropped.push_back(&l.rho);
  }
  return dropped;
}

Eigen::MatrixXd TangentCovariance(ceres::Problem* problem, const double* block) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> pairs = {{block, block}};
  CHECK(covariance.Compute(pairs, problem));
  const int size = problem->ParameterBlockTangentSize(block);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cov(size, size);
  CHECK(covariance.GetCovarianceBlockInTangentSpace(block, block, cov.data()));
  return cov;
}

class VioMarginalizationTest : public ::testing::Test {
 protected:
  VioMarginalizationTest() : vio_(/*seed=*/5, /*num_keyframes=*/5, /*landmarks_per_keyframe=*/8) {}
  test::SmallVioProblem vio_;
};

// Solve the full problem, then repeatedly marginalize the oldest keyframe and its landmarks (the
// second time together with the first prior), move the remaining states away and re-solve: the
// reduced problem returns to the full optimum and its marginal covariance of the newest pose
// equals the full problem's.
TEST_F(VioMarginalizationTest, ResolvingAfterMarginalizationGivesTheFullEstimate) {
  vio_.Perturb(0.05, 0.02, 0.05, 0.1);
  ceres::Problem problem(test::SmallVioProblem::ProblemOptions());
  vio_.AddToProblem(&problem);
  problem.SetParameterBlockConstant(vio_.extrinsic());
  problem.SetParameterBlockConstant(vio_.td());
  AddAnchorPriors(&vio_, &problem);
  Solve(&problem);
  const int newest = vio_.num_keyframes() - 1;
  const Eigen::MatrixXd full_covariance = TangentCovariance(&problem, vio_.pose(newest));
  std::vector<PoseBlock> full_poses;
  std::vector<SpeedBiasBlock> full_speed_bias;
  for (int k = 0; k < vio_.num_keyframes(); ++k) {
    full_poses.emplace_back(Eigen::Map<const PoseBlock>(vio_.pose(k)));
    full_speed_bias.emplace_back(Eigen::Map<const SpeedBiasBlock>(vio_.speed_bias(k)));
  }

  for (int oldest = 0; oldest < 2; ++oldest) {
    SCOPED_TRACE("after marginalizing keyframes up to " + std::to_string(oldest));
    const std::vector<double*> dropped = KeyframeBlocks(&vio_, oldest);
    StatusOr<LinearPrior> prior = Marginalize(problem, dropped);
    ASSERT_TRUE(prior.ok()) << prior.status().message();
    for (double* block : dropped) problem.RemoveParameterBlock(block);
    AddPrior(&problem, *prior);

    const Eigen::MatrixXd reduced_covariance = TangentCovariance(&problem, vio_.pose(newest));
    EXPECT_LT((reduced_covariance - full_covariance).norm(), 1e-6 * full_covariance.norm())
        << "full\n"
        << full_covariance << "\nreduced\n"
        << reduced_covariance;

    vio_.Perturb(0.05, 0.02, 0.05, 0.05);
    Solve(&problem);
    const PoseManifold manifold;
    for (int k = oldest + 1; k < vio_.num_keyframes(); ++k) {
      Eigen::Matrix<double, 6, 1> error;
      manifold.Minus(vio_.pose(k), full_poses[k].data(), error.data());
      EXPECT_LT(error.head<3>().norm(), 1e-7) << "position of keyframe " << k;
      EXPECT_LT(error.tail<3>().norm(), 1e-7) << "rotation of keyframe " << k;
      const SpeedBiasBlock sb_error = Eigen::Map<const SpeedBiasBlock>(vio_.speed_bias(k)) - full_speed_bias[k];
      EXPECT_LT(sb_error.norm(), 1e-6) << "speed and biases of keyframe " << k;
    }
  }
}

// Tangent direction of the prior's blocks for a global change of frame: rotation about world axis
// `axis` (through the origin) or translation along it.
Eigen::VectorXd GlobalMotionDirection(const LinearPrior& prior, test::SmallVioProblem* vio, const Eigen::Vector3d& axis,
                                      bool rotation) {
  Eigen::VectorXd direction = Eigen::VectorXd::Zero(prior.TangentSize());
  for (size_t i = 0; i < prior.blocks().size(); ++i) {
    const PriorBlock& b = prior.blocks()[i];
    const int offset = prior.TangentOffset(static_cast<int>(i));
    const bool is_body_pose = b.type == PriorBlockType::kPose && b.values != vio->extrinsic();
    if (is_body_pose) {
      const Eigen::Vector3d p = b.x0.head<3>();
      const Eigen::Quaterniond q(b.x0[6], b.x0[3], b.x0[4], b.x0[5]);
      direction.segment<3>(offset) = rotation ? axis.cross(p) : axis;
      if (rotation) direction.segment<3>(offset + 3) = q.conjugate() * axis;
    } else if (b.AmbientSize() == kSpeedBiasBlockSize && rotation) {
      direction.segment<3>(offset) = axis.cross(Eigen::Vector3d(b.x0.head<3>()));
    }
  }
  return direction.normalized();
}

double RelativeInformation(const Eigen::MatrixXd& H, const Eigen::VectorXd& direction) {
  const double largest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues().maxCoeff();
  return direction.dot(H * direction) / largest;
}

// Without any anchor, yaw and position are unobservable in VIO: the prior must not make them
// observable, while roll and pitch (through gravity) keep their information.
TEST_F(VioMarginalizationTest, PriorKeepsTheFourDofGaugeFree) {
  vio_.Perturb(0.05, 0.02, 0.05, 0.1);  // any linearization point: the invariance is exact
  ceres::Problem problem(test::SmallVioProblem::ProblemOptions());
  vio_.AddToProblem(&problem);
  StatusOr<LinearPrior> prior = Marginalize(problem, KeyframeBlocks(&vio_, 0));
  ASSERT_TRUE(prior.ok()) << prior.status().message();
  const Eigen::MatrixXd H = prior->Hessian();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  for (const Eigen::Vector3d& axis : {x, y, z}) {
    EXPECT_LT(RelativeInformation(H, GlobalMotionDirection(*prior, &vio_, axis, false)), 1e-12)
        << "translation along " << axis.transpose();
  }
  EXPECT_LT(RelativeInformation(H, GlobalMotionDirection(*prior, &vio_, z, true)), 1e-12) << "yaw";
  EXPECT_GT(RelativeInformation(H, GlobalMotionDirection(*prior, &vio_, x, true)), 1e-8) << "roll";
  EXPECT_GT(RelativeInformation(H, GlobalMotionDirection(*prior, &vio_, y, true)), 1e-8) << "pitch";
  // The gauge directions are not among the prior's rows.
  EXPECT_LE(prior->sqrt_information().rows(), prior->TangentSize() - 4);
}

TEST(MarginalizationFactor, JacobiansMatchNumericAwayFromTheLinearizationPoint) {
  std::mt19937 rng(17);
  const PoseManifold manifold;
  PoseBlock pose = ToPoseBlock(test::RandomPose(rng, 1.0, 2.0));
  SpeedBiasBlock speed_bias =
      test::MakeSpeedBias(RandomVector(rng, 1.0), RandomVector(rng, 0.01), RandomVector(rng, 0.1));
  double scalar = 0.02;
  std::vector<PriorBlock> blocks = {{pose.data(), PriorBlockType::kPose, pose},
                                    {speed_bias.data(), PriorBlockType::kEuclidean, speed_bias},
                                    {&scalar, PriorBlockType::kEuclidean, Eigen::VectorXd::Constant(1, scalar)}};
  const Eigen::MatrixXd J = Eigen::MatrixXd::Random(12, 16) * 10.0;
  StatusOr<LinearPrior> prior = LinearPrior::Create(blocks, J, Eigen::VectorXd::Random(12));
  ASSERT_TRUE(prior.ok()) << prior.status().message();
  const MarginalizationFactor factor(std::make_shared<const LinearPrior>(*prior));
  // Away from x0, where d(x [-] x0)/dx is no longer the identity.
  Eigen::Matrix<double, 6, 1> delta;
  delta << RandomVector(rng, 0.3), RandomVector(rng, 0.5);
  PoseBlock moved;
  manifold.Plus(pose.data(), delta.data(), moved.data());
  pose = moved;
  speed_bias += SpeedBiasBlock::Random();
  scalar += 0.01;
  EXPECT_TRUE(
      test::JacobiansMatchNumeric(factor, {pose.data(), speed_bias.data(), &scalar}, {&manifold, nullptr, nullptr}));
  // At x0 the residual is r0.
  double* at_x0[] = {blocks[0].x0.data(), blocks[1].x0.data(), blocks[2].x0.data()};
  Eigen::VectorXd residual(12);
  ASSERT_TRUE(factor.Evaluate(at_x0, residual.data(), nullptr));
  EXPECT_LT((residual - prior->residual_at_x0()).norm(), 1e-12);
}

TEST(Marginalization, RejectsBadInput) {
  double a[3] = {0, 0, 0}, b[4] = {0, 0, 0, 1}, not_in_problem[3] = {0, 0, 0};
  ceres::Problem problem;
  problem.AddParameterBlock(b, 4, new ceres::EigenQuaternionManifold);
  problem.AddResidualBlock(new LinearCost({Eigen::Matrix3d::Identity()}, Eigen::Vector3d::Ones()), nullptr, a);
  auto* mixed = new ceres::AutoDiffCostFunction<QuaternionNormCost, 1, 3, 4>(new QuaternionNormCost);
  problem.AddResidualBlock(mixed, nullptr, a, b);
  EXPECT_FALSE(Marginalize(problem, {not_in_problem}).ok());
  EXPECT_FALSE(Marginalize(problem, {a, a}).ok());
  const StatusOr<LinearPrior> unsupported = Marginalize(problem, {a});
  ASSERT_FALSE(unsupported.ok());
  EXPECT_NE(unsupported.status().message().find("PoseManifold"), std::string::npos);
  MarginalizationOptions options;
  options.relative_eigenvalue_threshold = 0.0;
  EXPECT_FALSE(Marginalize(problem, {b}, options).ok());
}

}  // namespace
}  // namespace vio
