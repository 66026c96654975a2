#include "vio/backend/linear_prior.h"

#include <string>
#include <utility>

#include "vio/backend/parameter_blocks.h"

namespace vio {

int PriorBlock::TangentSize() const { return type == PriorBlockType::kPose ? kPoseTangentSize : AmbientSize(); }

StatusOr<LinearPrior> LinearPrior::Create(std::vector<PriorBlock> blocks, Eigen::MatrixXd sqrt_information,
                                          Eigen::VectorXd residual_at_x0) {
  LinearPrior prior;
  int tangent_size = 0;
  for (size_t i = 0; i < blocks.size(); ++i) {
    const PriorBlock& b = blocks[i];
    const std::string label = "linear prior block " + std::to_string(i);
    if (b.values == nullptr) return Status::Error(label + ": no parameter block");
    if (b.type == PriorBlockType::kPose && b.AmbientSize() != kPoseBlockSize) {
      return Status::Error(label + ": a pose block has " + std::to_string(kPoseBlockSize) + " values, got " +
                           std::to_string(b.AmbientSize()));
    }
    if (b.AmbientSize() == 0) return Status::Error(label + ": empty block");
    if (!b.x0.allFinite()) return Status::Error(label + ": linearization point is not finite");
    prior.tangent_offsets_.push_back(tangent_size);
    tangent_size += b.TangentSize();
  }
  if (sqrt_information.cols() != tangent_size) {
    return Status::Error("linear prior: sqrt information has " + std::to_string(sqrt_information.cols()) +
                         " columns, the blocks' tangent size is " + std::to_string(tangent_size));
  }
  if (residual_at_x0.size() != sqrt_information.rows()) {
    return Status::Error("linear prior: residual has " + std::to_string(residual_at_x0.size()) +
                         " entries, sqrt information " + std::to_string(sqrt_information.rows()) + " rows");
  }
  if (!sqrt_information.allFinite() || !residual_at_x0.allFinite()) {
    return Status::Error("linear prior: sqrt information or residual is not finite");
  }
  prior.blocks_ = std::move(blocks);
  prior.sqrt_information_ = std::move(sqrt_information);
  prior.residual_at_x0_ = std::move(residual_at_x0);
  return prior;
}

}  // namespace vio
