#include "vio/backend/marginal_covariance.h"

#include <unordered_set>

#include <Eigen/Cholesky>

#include "linear_system.h"

namespace vio {

using backend_internal::Column;
using backend_internal::ColumnLayout;
using backend_internal::LinearSystem;

std::optional<Eigen::MatrixXd> MarginalCovariance(const ceres::Problem& problem, const double* block,
                                                  const std::vector<double*>& eliminated,
                                                  double min_reciprocal_condition_number) {
  if (!problem.HasParameterBlock(block) || problem.IsParameterBlockConstant(block)) return std::nullopt;
  const std::unordered_set<const double*> eliminated_set(eliminated.begin(), eliminated.end());
  std::vector<double*> parameter_blocks;
  problem.GetParameterBlocks(&parameter_blocks);
  ColumnLayout layout;
  for (double* p : parameter_blocks) {
    if (problem.IsParameterBlockConstant(p)) continue;
    const bool eliminate = eliminated_set.count(p) > 0;
    const int tangent_size = problem.ParameterBlockTangentSize(p);
    if (eliminate && (tangent_size != 1 || p == block)) return std::nullopt;
    layout.Add(p, eliminate, tangent_size);
  }
  layout.AssignOffsets();
  std::vector<ceres::ResidualBlockId> residual_blocks;
  problem.GetResidualBlocks(&residual_blocks);
  LinearSystem system;
  if (!backend_internal::Accumulate(problem, residual_blocks, layout, &system).ok()) return std::nullopt;

  // The eliminated blocks are mutually independent, so their information is diagonal and the
  // Schur complement is a rank-m update: S = H_kk - H_km diag(d)^-1 H_mk.
  const int m = layout.leading_size();
  const int k = layout.size() - m;
  const Eigen::VectorXd d = system.H.topLeftCorner(m, m).diagonal();
  if (m > 0 && !(d.minCoeff() > 0.0)) return std::nullopt;
  // H is symmetric by construction: one triangle tells whether two eliminated blocks are coupled.
  for (int j = 0; j + 1 < m; ++j) {
    if (system.H.col(j).segment(j + 1, m - j - 1).cwiseAbs().maxCoeff() != 0.0) return std::nullopt;
  }
  const Eigen::MatrixXd W = d.cwiseSqrt().cwiseInverse().asDiagonal() * system.H.topRightCorner(m, k);
  Eigen::MatrixXd S = system.H.bottomRightCorner(k, k);
  S.selfadjointView<Eigen::Lower>().rankUpdate(W.transpose(), -1.0);
  const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(S);
  if (llt.info() != Eigen::Success || !(llt.rcond() >= min_reciprocal_condition_number)) return std::nullopt;

  const Column* column = layout.Find(block);
  Eigen::MatrixXd selector = Eigen::MatrixXd::Zero(k, column->tangent_size);
  selector.middleRows(column->offset - m, column->tangent_size).setIdentity();
  const Eigen::MatrixXd covariance = llt.solve(selector).middleRows(column->offset - m, column->tangent_size);
  return 0.5 * (covariance + covariance.transpose());
}

}  // namespace vio
