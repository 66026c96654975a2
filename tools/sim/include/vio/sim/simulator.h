#pragma once
// Simulated visual-inertial sequences with exactly known calibration.
//
// Clocks: the trajectory, the IMU and the ground truth use the IMU clock, `t` in seconds relative to
// SimulatedSequence::time_origin_ns (written stamps are time_origin_ns + SecondsToNs(t)). Camera i
// stamps its images on its own clock: frame k has stamp t_cam = phase_i + k / rate_i (plus the
// origin) and was exposed at IMU time t_cam + td_i (vio/core/time.h), td_i = cameras[i].td.
// Exposure times are computed from the integer-ns stamp, so stamp + td is exactly the instant at
// which poses, features and images are generated.
//
// Feature level: landmarks are random points on the scene's walls (the same walls the renderer
// draws), observed by every camera whose image contains their projection.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vio/core/calibration.h"
#include "vio/core/imu.h"
#include "vio/core/se3.h"
#include "vio/core/status.h"
#include "vio/core/time.h"
#include "vio/io/euroc.h"
#include "vio/sim/render.h"
#include "vio/sim/scene.h"
#include "vio/sim/trajectory.h"

namespace vio::sim {

enum class TrajectoryType { kHuangCircle, kRichRotation, kGroundTruth };
/// "huang_circle" / "rich_rotation" / "groundtruth" (as written in scenario files).
const char* ToString(TrajectoryType type);
StatusOr<TrajectoryType> TrajectoryTypeFromString(const std::string& name);

struct TrajectoryOptions {
  TrajectoryType type = TrajectoryType::kHuangCircle;
  CircleTrajectoryOptions circle;
  RichRotationTrajectoryOptions rich_rotation;
  /// kGroundTruth: TUM or EuRoC file (an absolute path; the YAML loader resolves relative ones).
  std::string groundtruth_path;
  SplineFitOptions spline;

  Status Validate() const;
};

/// Narrow-band vibration (e.g. a MAV's rotors) on every axis: white noise through a band-pass
/// resonator (a pole pair at frequency_hz with -3 dB width bandwidth_hz, zeros at DC and Nyquist: it adds
/// almost nothing to a long integration), scaled to the given standard deviation per axis.
struct VibrationMode {
  double frequency_hz = 0.0;                            ///< In (0, rate_hz / 2).
  double bandwidth_hz = 0.0;                            ///< > 0.
  Eigen::Vector3d gyro_std = Eigen::Vector3d::Zero();   ///< rad/s, per axis of b.
  Eigen::Vector3d accel_std = Eigen::Vector3d::Zero();  ///< m/s^2, per axis of b.
};

/// Bias instability: a first-order Gauss-Markov error per axis, stationary from the first sample.
/// It is not part of the true biases written to the groundtruth (those are the slow random walk, as
/// a real groundtruth's bias estimates are): to the estimator it is correlated noise.
struct BiasInstability {
  double correlation_time_s = 1.0;                      ///< > 0.
  Eigen::Vector3d gyro_std = Eigen::Vector3d::Zero();   ///< rad/s, per axis.
  Eigen::Vector3d accel_std = Eigen::Vector3d::Zero();  ///< m/s^2, per axis.
};

struct ImuSimOptions {
  double rate_hz = 200.0;
  ImuNoise noise;                                 ///< Continuous-time densities (defaults: EuRoC ADIS16448).
  bool add_noise = true;                          ///< White noise on every sample.
  bool add_bias_random_walk = true;               ///< Biases drift from (bg0, ba0) with the random-walk densities.
  Eigen::Vector3d bg0 = Eigen::Vector3d::Zero();  ///< Initial gyro bias, rad/s, in b.
  Eigen::Vector3d ba0 = Eigen::Vector3d::Zero();  ///< Initial accelerometer bias, m/s^2, in b.
  /// Errors beyond the datasheet model, fitted to a real MAV IMU in configs/sim/euroc_room_real_imu_model.yaml;
  /// none by default. Drawn from their own random stream, so they leave the other errors unchanged.
  std::vector<VibrationMode> vibration;
  BiasInstability bias_instability;

  Status Validate() const;
};

/// One camera: calibration (intrinsics, T_b_c, rate_hz, td) and the phase of its stamp grid.
struct SimCamera {
  CameraCalibration calibration;
  double phase_s = 0.0;  ///< Camera-clock stamp of frame 0 relative to the origin (s), in [0, 1/rate).
};

struct FeatureOptions {
  double landmarks_per_m2 = 50.0;  ///< Landmark density on the walls.
  int max_per_frame = 500;         ///< Cap per image (Huang et al.); a fixed random priority keeps tracks stable.
  double pixel_noise_sigma = 1.0;  ///< Std of the noisy observations, pixels.
  double border_px = 2.0;          ///< Observations closer than this to the image edge are dropped.
  double min_depth_m = 0.1;

  Status Validate() const;
};

enum class GroundTruthRate { kImu, kCamera };

struct Scenario {
  TrajectoryOptions trajectory;
  ImuSimOptions imu;
  std::vector<SimCamera> cameras;
  SceneOptions scene;
  RenderOptions render;
  FeatureOptions features;
  /// Ground-truth rows at every IMU sample or at the exposure times of camera 0.
  GroundTruthRate groundtruth_rate = GroundTruthRate::kImu;
  /// Images are exposed no earlier than t_begin + margin and no later than t_end - margin, so IMU
  /// data brackets every image for any td within +-margin.
  double camera_margin_s = 0.25;
  uint64_t seed = 1;
  /// Absolute stamp of t = 0 for parametric trajectories; groundtruth-driven ones use the file's
  /// clock (first pose + start_s) instead.
  TimestampNs time_origin_ns = 1'600'000'000'000'000'000;

  Status Validate() const;
};

/// EuRoC cam0 / cam1 (sensor.yaml of V1_01: pinhole-radtan, 752x480, T_BS, 20 Hz), td = 0.
SimCamera EurocCam0();
SimCamera EurocCam1();

/// Huang, Liu & Wan's simulation (Sec. VII-B): circle trajectory, 200 Hz IMU with their noise,
/// random walks and constant initial biases, one 640x640 camera (f = 460, c = 255, no distortion)
/// at 20 Hz, R_b_c = 180 deg about x, p_b_c = [0.1, 0.04, 0.03] m, the given td (s), a room.
Scenario HuangCircleScenario(double td_s, uint64_t seed);

/// EuRoC cam0 and IMU noise, motion from a groundtruth file, a Vicon-like room.
Scenario EurocRoomScenario(const std::string& groundtruth_path, double td_s, uint64_t seed);

struct Landmark {
  int64_t id = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  ///< m, on wall `face`
  int face = 0;
};

struct FeatureObservation {
  int64_t landmark_id = 0;  ///< Track id: the same landmark has the same id in every frame and camera.
  Eigen::Vector2d uv_ideal = Eigen::Vector2d::Zero();  ///< Exact projection, pixels.
  Eigen::Vector2d uv_noisy = Eigen::Vector2d::Zero();  ///< With FeatureOptions::pixel_noise_sigma.
};

struct FeatureFrame {
  int camera = 0;
  int index = 0;            ///< Frame number within its camera.
  TimestampNs t_ns = 0;     ///< Camera-clock stamp, as written in cam<i>/data.csv.
  double t_exposure = 0.0;  ///< IMU-clock exposure time, s relative to the origin: stamp + td.
  Pose T_w_c;               ///< True camera pose at the exposure.
  std::vector<FeatureObservation> obs;
};

struct SimulatedSequence {
  /// True calibration: per camera intrinsics, T_b_c, rate and td; IMU noise and rate.
  RigCalibration truth;
  Eigen::Vector3d bg0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba0 = Eigen::Vector3d::Zero();
  TimestampNs time_origin_ns = 0;
  uint64_t seed = 0;
  std::shared_ptr<const Trajectory> trajectory;
  std::shared_ptr<const Scene> scene;
  std::vector<io::ImuRecord> imu;                  ///< Noisy, biased measurements.
  std::vector<io::GroundTruthRecord> groundtruth;  ///< Pose, velocity, true biases (17 EuRoC columns).
  /// Every camera's frames, ordered by stamp (camera index on ties).
  std::vector<FeatureFrame> frames;
  std::vector<Landmark> landmarks;  ///< Indexed by id.

  /// Seconds relative to the origin of an absolute stamp, and back.
  double ToSeconds(TimestampNs t_ns) const { return NsToSeconds(t_ns - time_origin_ns); }
  TimestampNs ToNs(double t) const { return time_origin_ns + SecondsToNs(t); }
  /// The IMU measurements as samples (t relative to the origin), for ImuPreintegration.
  std::vector<ImuSample> ImuSamples() const;
  /// Frames of one camera, in order.
  std::vector<const FeatureFrame*> CameraFrames(int camera) const;
};

/// Trajectory, IMU, ground truth, frame stamps and landmark observations (no images).
StatusOr<SimulatedSequence> SimulateFeatures(const Scenario& scenario);

/// A real IMU recorded along the trajectory, for hybrid sequences (rendered images, real IMU; see
/// vio/sim/recorded_imu.h). Stamps are on the sequence's clock (scenario.time_origin_ns + t).
struct RecordedImu {
  std::vector<io::ImuRecord> records;  ///< Strictly increasing stamps, at scenario.imu.rate_hz.
  /// The biases' estimates (e.g. a groundtruth's bg, ba columns), linearly interpolated at each
  /// sample; empty means zero biases.
  std::vector<io::GroundTruthRecord> biases;

  /// The biases at t_ns: interpolated between the neighbouring rows, clamped at the ends.
  void BiasesAt(TimestampNs t_ns, Eigen::Vector3d* bg, Eigen::Vector3d* ba) const;
};

/// The same with a caller-supplied trajectory in place of scenario.trajectory (which is then not
/// used): for motions the scenario kinds do not describe, e.g. the degenerate motions of the
/// initializer tests. Its t = 0 is scenario.time_origin_ns. With `recorded_imu`, its samples over
/// the trajectory's span replace the simulated IMU (scenario.imu then gives only the noise written
/// to the truth); an error when they do not cover the span or their rate is not scenario.imu.rate_hz.
StatusOr<SimulatedSequence> SimulateFeatures(const Scenario& scenario, std::shared_ptr<const Trajectory> trajectory,
                                             const RecordedImu* recorded_imu = nullptr);

/// True pixel of world point p_w in `frame` (exposure pose, the camera's exact model).
/// False when behind the camera or outside the image.
bool ProjectToFrame(const SimulatedSequence& sequence, const FeatureFrame& frame, const Eigen::Vector3d& p_w,
                    Eigen::Vector2d* uv);
/// The wall point seen at pixel uv of `frame` (ray cast); false when the pixel cannot be unprojected.
bool BackProjectFromFrame(const SimulatedSequence& sequence, const FeatureFrame& frame, const Eigen::Vector2d& uv,
                          Eigen::Vector3d* p_w);

/// Renders the frames of a sequence: one Renderer (bearing table) per camera, built once. Shares
/// the sequence's scene; the sequence itself may be destroyed afterwards.
class FrameRenderer {
 public:
  static StatusOr<FrameRenderer> Create(const SimulatedSequence& sequence, const RenderOptions& options);
  /// 8-bit grey image of `frame` with the configured noise, blur and exposure change; the pixel
  /// noise is seeded from (sequence seed, camera, frame index), so any frame renders identically
  /// alone or within the whole sequence.
  void Render(const FeatureFrame& frame, cv::Mat* image) const;

 private:
  FrameRenderer() = default;
  std::shared_ptr<const Scene> scene_;
  uint64_t seed_ = 0;
  RenderOptions options_;
  std::vector<Renderer> renderers_;
};

}  // namespace vio::sim
