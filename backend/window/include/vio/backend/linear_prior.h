#pragma once
// A Gaussian prior linearized once, at x0, on a set of parameter blocks (what marginalization
// leaves behind):
//   r(x) = r0 + J (x [-] x0),   cost = |r|^2 / 2,
// with [-] the block-wise Minus (PoseManifold for pose blocks, subtraction otherwise) and J
// (rows x total tangent size) fixed at x0: first-estimate Jacobians, so the prior's information
// never re-linearizes and cannot invent information along unobservable directions.

#include <vector>

#include <Eigen/Core>

#include "vio/core/status.h"

namespace vio {

/// How a prior block is differenced against its linearization point.
enum class PriorBlockType {
  kEuclidean,  ///< x - x0
  kPose,       ///< PoseManifold::Minus (7 ambient, 6 tangent)
};

struct PriorBlock {
  /// The estimator's parameter block (not owned): identifies the block in a ceres::Problem and
  /// must outlive every MarginalizationFactor built from this prior.
  double* values = nullptr;
  PriorBlockType type = PriorBlockType::kEuclidean;
  Eigen::VectorXd x0;  ///< linearization point (ambient)

  int AmbientSize() const { return static_cast<int>(x0.size()); }
  int TangentSize() const;
};

class LinearPrior {
 public:
  /// `sqrt_information` J has one column per tangent coordinate of `blocks` in order;
  /// `residual_at_x0` r0 one entry per row of J.
  static StatusOr<LinearPrior> Create(std::vector<PriorBlock> blocks, Eigen::MatrixXd sqrt_information,
                                      Eigen::VectorXd residual_at_x0);

  const std::vector<PriorBlock>& blocks() const { return blocks_; }
  const Eigen::MatrixXd& sqrt_information() const { return sqrt_information_; }
  const Eigen::VectorXd& residual_at_x0() const { return residual_at_x0_; }
  int TangentSize() const { return static_cast<int>(sqrt_information_.cols()); }
  /// True when the prior carries no information (no rows): it must not be added to a problem.
  bool empty() const { return sqrt_information_.rows() == 0; }
  /// Offset of block `i`'s tangent columns in J.
  int TangentOffset(int i) const { return tangent_offsets_[i]; }
  /// J^T J: the information of the kept blocks, in their tangent at x0.
  Eigen::MatrixXd Hessian() const { return sqrt_information_.transpose() * sqrt_information_; }

 private:
  LinearPrior() = default;

  std::vector<PriorBlock> blocks_;
  std::vector<int> tangent_offsets_;
  Eigen::MatrixXd sqrt_information_;
  Eigen::VectorXd residual_at_x0_;
};

}  // namespace vio
