#include "vio/core/calibration.h"

#include <cmath>

namespace vio {

Status ValidateCameras(const std::vector<CameraCalibration>& cameras, size_t max_cameras, const std::string& field) {
  if (cameras.empty()) return Status::Error(field + " is empty: one camera (camera 0) is needed");
  if (cameras.size() > max_cameras) {
    return Status::Error(field + " holds " + std::to_string(cameras.size()) + " cameras; this consumer uses " +
                         std::to_string(max_cameras) + " (monocular: camera 0 only)");
  }
  for (size_t i = 0; i < cameras.size(); ++i) {
    const CameraCalibration& camera = cameras[i];
    const std::string name = field + "[" + std::to_string(i) + "]";
    if (StatusOr<std::unique_ptr<CameraModel>> model = camera.MakeModel(); !model.ok()) {
      return Status::Error(name + ": " + model.status().message());
    }
    if (!camera.T_b_c.p().allFinite() || !camera.T_b_c.q().coeffs().allFinite()) {
      return Status::Error(name + ".T_b_c is not finite");
    }
    if (!std::isfinite(camera.td)) return Status::Error(name + ".td must be finite");
  }
  return Status::Ok();
}

}  // namespace vio
