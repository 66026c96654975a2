#pragma once
// Writing simulated sequences in the EuRoC ASL layout, and the truth file that goes with them.
//
//   <out>/mav0/cam<i>/data.csv, data/<t_ns>.png, sensor.yaml     (8-bit grey PNG, camera-clock stamps)
//   <out>/mav0/imu0/data.csv, sensor.yaml
//   <out>/mav0/state_groundtruth_estimate0/data.csv              (17 EuRoC columns)
//   <out>/mav0/truth.yaml                                        (see SimTruth)
//   <out>/mav0/features.csv, landmarks.csv                       (feature-level observations)
//
// Feature-level mode (WriteOptions::images = false) writes no cam<i>/ folders, only IMU, ground
// truth, truth.yaml (which holds the camera calibrations) and the feature files.
//
// features.csv columns: t_ns (camera-clock stamp), camera, landmark_id, u_ideal, v_ideal, u_noisy,
// v_noisy (pixels); landmarks.csv: landmark_id, x, y, z (m, world).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vio/core/calibration.h"
#include "vio/core/status.h"
#include "vio/core/time.h"
#include "vio/sim/render.h"
#include "vio/sim/simulator.h"

namespace vio::sim {

/// What truth.yaml holds. Per camera: name, model, size, params, T_b_c, rate_hz, td (s). IMU: rate and
/// noise densities, initial biases; gravity in world; scale (always 1: the simulator is metric).
struct SimTruth {
  RigCalibration rig;
  Eigen::Vector3d bg0 = Eigen::Vector3d::Zero();  ///< rad/s, in b
  Eigen::Vector3d ba0 = Eigen::Vector3d::Zero();  ///< m/s^2, in b
  Eigen::Vector3d gravity_w = GravityWorld();
  double scale = 1.0;
  TimestampNs time_origin_ns = 0;
  uint64_t seed = 0;
};

SimTruth MakeTruth(const SimulatedSequence& sequence);

/// `path` is the truth.yaml file.
Status WriteTruth(const std::string& path, const SimTruth& truth);
StatusOr<SimTruth> ReadTruth(const std::string& path);
/// truth.yaml of a sequence root (the folder holding mav0/, or mav0/ itself).
std::string TruthPath(const std::string& root);
/// The truth of the sequence at `root` as it now stands: truth.yaml, with each camera's td moved by
/// the shifts that vio_timeshift recorded (timeshift.yaml beside mav0/, followed through copies of
/// copies). Use this, not ReadTruth, wherever a sequence may be a time-shifted copy.
StatusOr<SimTruth> ReadSequenceTruth(const std::string& root);

/// The true camera-IMU calibration of one camera of a sequence, and where it came from.
struct CameraTruth {
  Pose T_b_c;
  double td = 0.0;     ///< s: an image stamped t_cam was exposed at IMU time t_cam + td.
  std::string source;  ///< "sim_truth" or "sensor_yaml"
};

/// The simulator's truth (ReadSequenceTruth) of the camera named like `sensor_yaml` when the
/// sequence at `root` has a truth file, else `sensor_yaml` itself (EuRoC is hardware-synchronized;
/// a simulated sequence's sensor.yaml has no td). An error when the truth file lacks that camera.
StatusOr<CameraTruth> LookupCameraTruth(const std::string& root, const CameraCalibration& sensor_yaml);

struct WriteOptions {
  bool images = true;       ///< Render and write PNGs (false: feature-level mode).
  bool features = true;     ///< Write features.csv and landmarks.csv.
  int png_compression = 1;  ///< zlib level 0-9; 1 is fast and still compact for these textures.
  RenderOptions render;

  Status Validate() const;
};

/// Writes the whole sequence under `out_dir` (created when absent), logging progress.
Status WriteSequence(const std::string& out_dir, const SimulatedSequence& sequence, const WriteOptions& options);

Status WriteFeaturesCsv(const std::string& path, const SimulatedSequence& sequence);
Status WriteLandmarksCsv(const std::string& path, const std::vector<Landmark>& landmarks);

}  // namespace vio::sim
