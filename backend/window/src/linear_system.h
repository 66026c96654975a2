#pragma once
// The Gauss-Newton system H = sum J^T J, g = sum J^T r of a set of residual blocks, stacked over
// their parameter blocks' tangent spaces: what marginalization and the pose covariance both build.

#include <unordered_map>
#include <vector>

#include <ceres/problem.h>
#include <Eigen/Core>

#include "vio/core/status.h"

namespace vio::backend_internal {

/// One parameter block's columns in the stacked linear system.
struct Column {
  double* values = nullptr;
  bool leading = false;  ///< placed before the others (the blocks to eliminate)
  int tangent_size = 0;
  int offset = 0;
};

/// Parameter blocks with their tangent columns, the leading ones first.
class ColumnLayout {
 public:
  void Add(double* values, bool leading, int tangent_size);
  /// Orders the columns (leading first, otherwise as added) and assigns their offsets.
  void AssignOffsets();
  const Column* Find(const double* values) const;
  const std::vector<Column>& columns() const { return columns_; }
  int size() const { return size_; }
  int leading_size() const { return leading_size_; }

 private:
  std::vector<Column> columns_;
  std::unordered_map<const double*, int> index_;
  int size_ = 0;
  int leading_size_ = 0;
};

struct LinearSystem {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
};

/// Linearizes every residual block at the problem's current values (loss functions applied) into
/// H and g; parameter blocks missing from `layout` (constant ones) get no columns. An error names
/// the residual block that does not evaluate to finite values.
Status Accumulate(const ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& residual_blocks,
                  const ColumnLayout& layout, LinearSystem* system);

}  // namespace vio::backend_internal
