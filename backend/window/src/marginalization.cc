#include "vio/backend/marginalization.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include <ceres/manifold.h>
#include <Eigen/Eigenvalues>

#include "linear_system.h"
#include "vio/backend/pose_manifold.h"

namespace vio {
namespace {

using backend_internal::Accumulate;
using backend_internal::Column;
using backend_internal::ColumnLayout;
using backend_internal::LinearSystem;

// Eigen-decomposition of a symmetric matrix, keeping eigenvalues above threshold * largest.
struct TruncatedEigen {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;  // columns
};

TruncatedEigen Decompose(const Eigen::MatrixXd& A, double relative_threshold) {
  TruncatedEigen out;
  if (A.rows() == 0) return out;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(0.5 * (A + A.transpose()));
  const Eigen::VectorXd& lambda = solver.eigenvalues();  // ascending
  const double cutoff = relative_threshold * std::max(lambda.maxCoeff(), 0.0);
  int first = 0;
  while (first < lambda.size() && !(lambda[first] > cutoff)) ++first;
  out.values = lambda.tail(lambda.size() - first);
  out.vectors = solver.eigenvectors().rightCols(lambda.size() - first);
  return out;
}

StatusOr<PriorBlockType> KeptBlockType(const ceres::Problem& problem, const double* values) {
  const ceres::Manifold* manifold = problem.GetManifold(values);
  if (manifold == nullptr) return PriorBlockType::kEuclidean;
  if (dynamic_cast<const PoseManifold*>(manifold) != nullptr) return PriorBlockType::kPose;
  return Status::Error("marginalization: a kept parameter block of size " +
                       std::to_string(problem.ParameterBlockSize(values)) +
                       " has a manifold other than PoseManifold; linear priors support only Euclidean and pose blocks");
}

}  // namespace

StatusOr<LinearPrior> Marginalize(const ceres::Problem& problem, const std::vector<double*>& dropped,
                                  const MarginalizationOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  const std::unordered_set<const double*> dropped_set(dropped.begin(), dropped.end());
  if (dropped_set.size() != dropped.size()) return Status::Error("marginalization: a dropped block is listed twice");

  std::vector<ceres::ResidualBlockId> residual_blocks;
  std::unordered_set<ceres::ResidualBlockId> seen;
  for (double* block : dropped) {
    if (!problem.HasParameterBlock(block)) {
      return Status::Error("marginalization: a dropped parameter block is not in the problem");
    }
    std::vector<ceres::ResidualBlockId> touching;
    problem.GetResidualBlocksForParameterBlock(block, &touching);
    for (ceres::ResidualBlockId id : touching) {
      if (seen.insert(id).second) residual_blocks.push_back(id);
    }
  }

  ColumnLayout layout;
  std::unordered_map<const double*, PriorBlockType> kept_types;
  for (ceres::ResidualBlockId id : residual_blocks) {
    std::vector<double*> parameters;
    problem.GetParameterBlocksForResidualBlock(id, &parameters);
    for (double* p : parameters) {
      if (problem.IsParameterBlockConstant(p)) continue;
      const bool is_dropped = dropped_set.count(p) > 0;
      if (!is_dropped && kept_types.count(p) == 0) {
        StatusOr<PriorBlockType> type = KeptBlockType(problem, p);
        if (!type.ok()) return type.status();
        kept_types[p] = *type;
      }
      layout.Add(p, is_dropped, problem.ParameterBlockTangentSize(p));
    }
  }
  layout.AssignOffsets();

  LinearSystem system;
  if (Status s = Accumulate(problem, residual_blocks, layout, &system); !s.ok()) {
    return Status::Error("marginalization: " + s.message());
  }

  // Jacobi scaling: unit diagonal where there is information.
  const int n = layout.size();
  const int m = layout.leading_size();
  const int k = n - m;
  Eigen::VectorXd scale(n);
  for (int i = 0; i < n; ++i) scale[i] = system.H(i, i) > 0.0 ? 1.0 / std::sqrt(system.H(i, i)) : 1.0;
  const Eigen::MatrixXd Hs = scale.asDiagonal() * system.H * scale.asDiagonal();
  const Eigen::VectorXd gs = scale.asDiagonal() * system.g;

  const TruncatedEigen mm = Decompose(Hs.topLeftCorner(m, m), options.relative_eigenvalue_threshold);
  const Eigen::MatrixXd H_mm_pinv = mm.vectors * mm.values.cwiseInverse().asDiagonal() * mm.vectors.transpose();
  const Eigen::MatrixXd H_km_pinv = Hs.bottomLeftCorner(k, m) * H_mm_pinv;
  const Eigen::MatrixXd H_schur = Hs.bottomRightCorner(k, k) - H_km_pinv * Hs.topRightCorner(m, k);
  const Eigen::VectorXd g_schur = gs.tail(k) - H_km_pinv * gs.head(m);

  const TruncatedEigen kk = Decompose(H_schur, options.relative_eigenvalue_threshold);
  const Eigen::VectorXd sqrt_values = kk.values.cwiseSqrt();
  // Undo the scaling on the kept coordinates: H* = D^-1 V S V^T D^-1.
  Eigen::MatrixXd sqrt_information =
      sqrt_values.asDiagonal() * kk.vectors.transpose() * scale.tail(k).cwiseInverse().asDiagonal();
  Eigen::VectorXd residual = sqrt_values.cwiseInverse().asDiagonal() * kk.vectors.transpose() * g_schur;

  std::vector<PriorBlock> blocks;
  for (const Column& c : layout.columns()) {
    if (c.leading) continue;
    PriorBlock b;
    b.values = c.values;
    b.type = kept_types.at(c.values);
    b.x0 = Eigen::Map<const Eigen::VectorXd>(c.values, problem.ParameterBlockSize(c.values));
    blocks.push_back(std::move(b));
  }
  if (sqrt_information.rows() == 0) {
    // Nothing observable is left about the kept blocks.
    blocks.clear();
    sqrt_information.resize(0, 0);
  }
  return LinearPrior::Create(std::move(blocks), std::move(sqrt_information), std::move(residual));
}

}  // namespace vio
