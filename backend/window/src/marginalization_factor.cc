#include "vio/backend/marginalization_factor.h"

#include <utility>

#include <glog/logging.h>

#include "vio/backend/pose_manifold.h"

namespace vio {

MarginalizationFactor::MarginalizationFactor(std::shared_ptr<const LinearPrior> prior) : prior_(std::move(prior)) {
  CHECK(prior_ != nullptr);
  set_num_residuals(static_cast<int>(prior_->residual_at_x0().size()));
  for (const PriorBlock& b : prior_->blocks()) mutable_parameter_block_sizes()->push_back(b.AmbientSize());
}

std::vector<double*> MarginalizationFactor::ParameterBlocks() const {
  std::vector<double*> blocks;
  for (const PriorBlock& b : prior_->blocks()) blocks.push_back(b.values);
  return blocks;
}

bool MarginalizationFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const LinearPrior& prior = *prior_;
  const std::vector<PriorBlock>& blocks = prior.blocks();
  Eigen::VectorXd dx(prior.TangentSize());
  for (size_t i = 0; i < blocks.size(); ++i) {
    const PriorBlock& b = blocks[i];
    const int offset = prior.TangentOffset(static_cast<int>(i));
    if (b.type == PriorBlockType::kPose) {
      PoseManifold().Minus(parameters[i], b.x0.data(), dx.data() + offset);
    } else {
      dx.segment(offset, b.AmbientSize()) = Eigen::Map<const Eigen::VectorXd>(parameters[i], b.AmbientSize()) - b.x0;
    }
  }
  const Eigen::MatrixXd& J = prior.sqrt_information();
  Eigen::Map<Eigen::VectorXd>{residuals, num_residuals()} = prior.residual_at_x0() + J * dx;
  if (jacobians == nullptr) return true;

  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (size_t i = 0; i < blocks.size(); ++i) {
    if (jacobians[i] == nullptr) continue;
    const PriorBlock& b = blocks[i];
    const int offset = prior.TangentOffset(static_cast<int>(i));
    Eigen::Map<RowMajorMatrix> out(jacobians[i], num_residuals(), b.AmbientSize());
    if (b.type == PriorBlockType::kPose) {
      out = J.middleCols(offset, kPoseTangentSize) * PoseManifold::MinusJacobianAt(parameters[i], b.x0.data());
    } else {
      out = J.middleCols(offset, b.AmbientSize());
    }
  }
  return true;
}

}  // namespace vio
