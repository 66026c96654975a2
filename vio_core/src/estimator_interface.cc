#include "vio/core/estimator_interface.h"

namespace vio {

const CameraEstimate& EstimatorFrameOutput::camera0() const {
  CHECK(!cameras.empty()) << "estimator output without cameras";
  return cameras.front();
}

std::string ToString(EstimatorStatus status) {
  switch (status) {
    case EstimatorStatus::kNotStarted: return "not_started";
    case EstimatorStatus::kTracking: return "tracking";
    case EstimatorStatus::kFailed: return "failed";
  }
  return "unknown";
}

std::string ToString(EstimatorFailure failure) {
  switch (failure) {
    case EstimatorFailure::kNone: return "none";
    case EstimatorFailure::kTooFewTracks: return "too_few_tracks";
    case EstimatorFailure::kImuGap: return "imu_gap";
    case EstimatorFailure::kSolverFailed: return "solver_failed";
    case EstimatorFailure::kBiasImplausible: return "bias_implausible";
    case EstimatorFailure::kStateJump: return "state_jump";
  }
  return "unknown";
}

}  // namespace vio
