#pragma once
// Sensor-rig calibration as plain data: what a dataset's sensor.yaml files or a simulator's truth
// file say, and what the estimator refines online.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vio/core/camera.h"
#include "vio/core/imu.h"
#include "vio/core/se3.h"
#include "vio/core/status.h"

namespace vio {

struct CameraCalibration {
  std::string name = "cam0";
  CameraModelType model = CameraModelType::kPinholeRadtan;
  int width = 752;
  int height = 480;
  Eigen::VectorXd params;  ///< See camera.h for the order per model.
  Pose T_b_c;              ///< Camera in IMU body frame: p_b = T_b_c * p_c (EuRoC's T_BS).
  double rate_hz = 20.0;
  double td = 0.0;  ///< Time offset in seconds (see vio/core/time.h).

  StatusOr<std::unique_ptr<CameraModel>> MakeModel() const { return CameraModel::Create(model, width, height, params); }
};

/// Checks the camera list of a consumer's sensors: at least one camera and at most `max_cameras`
/// (a monocular consumer says so here), each with a valid model and a finite T_b_c and td. The
/// message starts with `field` (e.g. "sensors.cameras") and names the failing camera.
Status ValidateCameras(const std::vector<CameraCalibration>& cameras, size_t max_cameras, const std::string& field);

struct ImuCalibration {
  ImuNoise noise;
  double rate_hz = 200.0;
};

struct RigCalibration {
  std::vector<CameraCalibration> cameras;
  ImuCalibration imu;
};

}  // namespace vio
