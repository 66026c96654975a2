#include "linear_system.h"

#include <algorithm>
#include <string>

#include <ceres/cost_function.h>

namespace vio::backend_internal {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

void ColumnLayout::Add(double* values, bool leading, int tangent_size) {
  if (index_.count(values) > 0) return;
  index_[values] = static_cast<int>(columns_.size());
  columns_.push_back({values, leading, tangent_size, 0});
}

void ColumnLayout::AssignOffsets() {
  std::stable_partition(columns_.begin(), columns_.end(), [](const Column& c) { return c.leading; });
  int offset = 0;
  for (size_t i = 0; i < columns_.size(); ++i) {
    index_[columns_[i].values] = static_cast<int>(i);
    columns_[i].offset = offset;
    offset += columns_[i].tangent_size;
    if (columns_[i].leading) leading_size_ = offset;
  }
  size_ = offset;
}

const Column* ColumnLayout::Find(const double* values) const {
  const auto it = index_.find(values);
  return it == index_.end() ? nullptr : &columns_[it->second];
}

Status Accumulate(const ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& residual_blocks,
                  const ColumnLayout& layout, LinearSystem* system) {
  system->H = Eigen::MatrixXd::Zero(layout.size(), layout.size());
  system->g = Eigen::VectorXd::Zero(layout.size());
  std::vector<double*> parameters;
  std::vector<RowMajorMatrix> jacobians;
  std::vector<double*> jacobian_ptrs;
  std::vector<const Column*> columns;
  std::vector<int> local_offsets;
  Eigen::VectorXd residual, Jtr;
  Eigen::MatrixXd J, JtJ;
  for (size_t r = 0; r < residual_blocks.size(); ++r) {
    problem.GetParameterBlocksForResidualBlock(residual_blocks[r], &parameters);
    const int num_residuals = problem.GetCostFunctionForResidualBlock(residual_blocks[r])->num_residuals();
    jacobians.resize(parameters.size());
    jacobian_ptrs.assign(parameters.size(), nullptr);
    columns.assign(parameters.size(), nullptr);
    local_offsets.assign(parameters.size(), 0);
    int width = 0;
    for (size_t i = 0; i < parameters.size(); ++i) {
      columns[i] = layout.Find(parameters[i]);
      if (columns[i] == nullptr) continue;  // constant block
      jacobians[i].resize(num_residuals, columns[i]->tangent_size);
      jacobian_ptrs[i] = jacobians[i].data();
      local_offsets[i] = width;
      width += columns[i]->tangent_size;
    }
    residual.resize(num_residuals);
    double cost = 0.0;
    if (!problem.EvaluateResidualBlock(residual_blocks[r], /*apply_loss_function=*/true, &cost, residual.data(),
                                       jacobian_ptrs.data()) ||
        !residual.allFinite()) {
      return Status::Error("residual block " + std::to_string(r) + " does not evaluate to a finite value");
    }
    // The block's Jacobian side by side, so that J^T J and J^T r are one product each (rather than
    // one small product per pair of parameter blocks), then scattered into H and g.
    J.resize(num_residuals, width);
    for (size_t i = 0; i < parameters.size(); ++i) {
      if (columns[i] == nullptr) continue;
      if (!jacobians[i].allFinite()) {
        return Status::Error("residual block " + std::to_string(r) + " has a non-finite Jacobian");
      }
      J.middleCols(local_offsets[i], columns[i]->tangent_size) = jacobians[i];
    }
    JtJ.noalias() = J.transpose() * J;
    Jtr.noalias() = J.transpose() * residual;
    for (size_t a = 0; a < parameters.size(); ++a) {
      if (columns[a] == nullptr) continue;
      system->g.segment(columns[a]->offset, columns[a]->tangent_size) +=
          Jtr.segment(local_offsets[a], columns[a]->tangent_size);
      for (size_t b = 0; b < parameters.size(); ++b) {
        if (columns[b] == nullptr) continue;
        system->H.block(columns[a]->offset, columns[b]->offset, columns[a]->tangent_size, columns[b]->tangent_size) +=
            JtJ.block(local_offsets[a], local_offsets[b], columns[a]->tangent_size, columns[b]->tangent_size);
      }
    }
  }
  return Status::Ok();
}

}  // namespace vio::backend_internal
