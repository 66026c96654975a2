#include "vio/msckf/msckf.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <sstream>
#include <utility>

#include "vio/core/so3.h"
#include "vio/core/time.h"
#include "vio/msckf/interpolation.h"
#include "vio/msckf/measurement.h"
#include "vio/msckf/propagation.h"
#include "vio/msckf/state.h"
#include "vio/msckf/triangulation.h"
#include "vio/msckf/update.h"
#include "vio/msckf/zupt.h"

namespace vio {
namespace {

using msckf::CameraState;
using msckf::Clone;
using msckf::ImuState;
using msckf::kCloneDim;
using msckf::kImuBa;
using msckf::kImuBg;
using msckf::kImuDim;
using msckf::kImuP;
using msckf::kImuTheta;
using msckf::kImuV;

/// Two stamps closer than this (s) are the same frame; stamps come from integer nanoseconds.
constexpr double kSameStampTolerance = 1e-6;
constexpr double kDegToRad = M_PI / 180.0;

std::string Seconds(double t) {
  std::ostringstream out;
  out.precision(6);
  out << std::fixed << t << " s";
  return out.str();
}

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double CpuMsSince(std::clock_t start) { return 1e3 * static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC; }

/// Which clones an observation's pose comes from: one clone (the base camera) or two to
/// interpolate between.
struct PoseSource {
  int first = -1;   ///< clone index
  int second = -1;  ///< -1: the first clone's pose itself
  double lambda = 0.0;
  double interval = 0.0;  ///< base-camera time between the two clones (s)
};

struct Observation {
  int camera = 0;
  double t_cam = 0.0;  ///< the camera's own stamp
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  /// Other cameras: the IMU's pose at the exposure relative to the interpolation of the bounding
  /// clones (msckf::InterpolationCorrection), set when the later clone is taken; identity before
  /// and for camera 0.
  Pose correction;
  bool corrected = false;
};

struct Track {
  std::vector<Observation> observations;
  bool lost = false;
};

/// correction * T_b_c (camera 0 and uncorrected observations: T_b_c itself, bit for bit).
Pose CorrectedExtrinsic(const Observation& o, const CameraState& camera) {
  return o.corrected ? o.correction * camera.T_b_c : camera.T_b_c;
}

/// Tracks are per camera: each camera's tracker numbers its features on its own.
using TrackKey = std::pair<int, FeatureId>;

/// Stacked, projected rows of the features used in one update.
struct StackedMeasurement {
  Eigen::MatrixXd H;
  Eigen::VectorXd r;
  int features = 0;
  int gated = 0;
  int candidates = 0;
};

Status CheckFrame(const TrackedFrame& frame, int num_cameras) {
  if (!std::isfinite(frame.t)) return Status::Error("frame time is not finite");
  if (frame.camera < 0 || frame.camera >= num_cameras) {
    return Status::Error("frame at " + Seconds(frame.t) + " names camera " + std::to_string(frame.camera) + " of " +
                         std::to_string(num_cameras));
  }
  for (const FeatureObservation& f : frame.features) {
    if (!f.pixel.allFinite()) {
      return Status::Error("frame at " + Seconds(frame.t) + ": feature " + std::to_string(f.id) +
                           " has a non-finite pixel");
    }
    if (f.camera != frame.camera) {
      return Status::Error("frame at " + Seconds(frame.t) + " of camera " + std::to_string(frame.camera) +
                           ": feature " + std::to_string(f.id) + " names camera " + std::to_string(f.camera));
    }
  }
  return Status::Ok();
}

/// Variance from a covariance block, or the fallback sigma^2 where the block is zero.
Eigen::Matrix3d CovarianceOr(const Eigen::Matrix3d& covariance, double sigma) {
  if (covariance.allFinite() && !covariance.isZero(0.0)) return covariance;
  return Eigen::Matrix3d::Identity() * sigma * sigma;
}

}  // namespace

Status MsckfSensors::Validate() const {
  // The filter reads any number of cameras; the bound is only a sanity check.
  constexpr size_t kMaxCameras = 16;
  if (Status s = ValidateCameras(cameras, kMaxCameras, "msckf sensors.cameras"); !s.ok()) return s;
  if (Status s = imu_noise.Validate(); !s.ok()) return Status::Error("msckf sensors: " + s.message());
  return Status::Ok();
}

struct MsckfEstimator::Impl {
  Impl(const MsckfOptions& o, const MsckfSensors& s) : options(o), sensors(s) {}

  Status Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& frames, const ImuBuffer& imu);
  StatusOr<EstimatorFrameOutput> AddFrame(const TrackedFrame& frame, const ImuBuffer& imu);
  StatusOr<EstimatorFrameOutput> AddBaseFrame(const TrackedFrame& frame, const ImuBuffer& imu);
  void Propagate(const ImuBuffer& imu);
  void Reset();
  Status Fail(EstimatorFailure reason, const std::string& message);

  void InitializeCovariance(const InitEstimate& estimate);
  Status PropagateTo(double t_imu, const ImuBuffer& imu);
  void AddClone(double t_cam, const ImuBuffer& imu);
  void AddObservations(const TrackedFrame& frame);
  /// Sets the interpolation correction of the other cameras' observations exposed between
  /// `previous` (the state at the newest clone) and the just propagated state.
  void CorrectInterpolation(const ImuState& previous, const ImuBuffer& imu);
  std::vector<TrackKey> SelectFeatures() const;
  std::optional<PoseSource> FindPoseSource(const Observation& obs) const;
  /// The pose of an observation: the clone's, or interpolated between two (current or first estimates).
  Pose PoseAt(const PoseSource& source, bool first_estimate) const;
  /// Appends the feature's projected, gated rows; false when it was not usable.
  bool LinearizeFeature(const Track& track, StackedMeasurement* stacked);
  StackedMeasurement Update(const std::vector<TrackKey>& keys);
  void ApplyCorrection(const Eigen::VectorXd& dx);
  void MarginalizeOldestClone();
  /// At a standstill (vio/msckf/zupt.h; the state propagated to the frame from `t_previous`):
  /// applies the zero-velocity update and returns true; else changes nothing.
  bool ZeroVelocityUpdate(const TrackedFrame& frame, double t_previous, const ImuBuffer& imu);
  /// Removes the other cameras' observations exposed after the newest clone.
  void DropObservationsAfterNewestClone();
  Status CheckHealth();
  double ChiSquare(int dof);
  EstimatorFrameOutput MakeOutput(double t_cam) const;
  void RestartPropagation(const ImuBuffer& imu);

  int dim() const { return static_cast<int>(P.rows()); }
  double td0() const { return cameras[0].td; }

  MsckfOptions options;
  MsckfSensors sensors;
  EstimatorStatus status = EstimatorStatus::kNotStarted;
  EstimatorFailure failure = EstimatorFailure::kNone;
  std::string failure_message;

  ImuState imu_state;
  /// The IMU state's first estimate (propagated, before the update): the start of the next
  /// interval's transition matrix with first-estimate Jacobians.
  ImuState imu_first;
  std::vector<CameraState> cameras;
  std::vector<Clone> clones;
  int calibration_end = kImuDim;  ///< first column of the clones
  Eigen::MatrixXd P;
  std::map<TrackKey, Track> tracks;
  std::map<int, double> chi2_table;
  int frames_without_update = 0;
  std::optional<PropagatedState> propagated;
  /// Camera 0's features of the previous base frame (the standstill detector's disparity).
  std::vector<FeatureObservation> previous_base_features;
  std::map<int, double> zupt_chi2_table;
  int zero_velocity_updates = 0;  ///< since Start()
  int standstill_frames = 0;      ///< base frames in a row with a zero-velocity update
};

// ---------------------------------------------------------------------------------------------
// Start, reset, failure.

void MsckfEstimator::Impl::Reset() {
  status = EstimatorStatus::kNotStarted;
  failure = EstimatorFailure::kNone;
  failure_message.clear();
  cameras.clear();
  clones.clear();
  tracks.clear();
  P.resize(0, 0);
  frames_without_update = 0;
  propagated.reset();
  previous_base_features.clear();
  zero_velocity_updates = 0;
  standstill_frames = 0;
}

Status MsckfEstimator::Impl::Fail(EstimatorFailure reason, const std::string& message) {
  status = EstimatorStatus::kFailed;
  failure = reason;
  failure_message = ToString(reason) + ": " + message;
  propagated.reset();
  LOG(WARNING) << "msckf failed: " << failure_message;
  return Status::Error("msckf failed: " + failure_message, StatusCode::kFailed);
}

void MsckfEstimator::Impl::InitializeCovariance(const InitEstimate& estimate) {
  int index = kImuDim;
  for (CameraState& c : cameras) {
    c.extrinsic_index = options.estimate_extrinsic ? index : -1;
    index += options.estimate_extrinsic ? 6 : 0;
    c.td_index = options.estimate_td ? index : -1;
    index += options.estimate_td ? 1 : 0;
    c.intrinsics_index = options.estimate_intrinsics ? index : -1;
    index += options.estimate_intrinsics ? c.model->num_params() : 0;
  }
  calibration_end = index;
  P = Eigen::MatrixXd::Zero(index, index);

  // Attitude: tilt and yaw in the world frame, then into the body frame of the right perturbation.
  const double tilt_var = estimate.gravity_covariance.isZero(0.0) || !estimate.gravity_covariance.allFinite()
                              ? std::pow(options.initial_tilt_sigma_deg * kDegToRad, 2)
                              : 0.5 * estimate.gravity_covariance.trace();
  const double yaw_var = std::pow(options.initial_yaw_sigma_deg * kDegToRad, 2);
  const Eigen::Matrix3d world_attitude = Eigen::Vector3d(tilt_var, tilt_var, yaw_var).asDiagonal();
  const Eigen::Matrix3d R_w_b = imu_state.q_w_b.toRotationMatrix();
  P.block<3, 3>(kImuTheta, kImuTheta) = R_w_b.transpose() * world_attitude * R_w_b;
  P.block<3, 3>(kImuP, kImuP) = Eigen::Matrix3d::Identity() * std::pow(options.initial_position_sigma_m, 2);
  P.block<3, 3>(kImuV, kImuV) = Eigen::Matrix3d::Identity() * std::pow(options.initial_velocity_sigma_m_s, 2);
  P.block<3, 3>(kImuBg, kImuBg) = CovarianceOr(estimate.bg_covariance, options.initial_gyro_bias_sigma);
  P.block<3, 3>(kImuBa, kImuBa) = CovarianceOr(estimate.ba_covariance, options.initial_accel_bias_sigma);
  for (size_t i = 0; i < cameras.size(); ++i) {
    const CameraState& c = cameras[i];
    const bool base = i == 0;
    if (c.extrinsic_index >= 0) {
      const double rot_sigma = options.extrinsic_rotation_sigma_deg * kDegToRad;
      P.block<3, 3>(c.extrinsic_index, c.extrinsic_index) = base ? CovarianceOr(estimate.R_b_c_covariance, rot_sigma)
                                                                 : Eigen::Matrix3d::Identity() * rot_sigma * rot_sigma;
      P.block<3, 3>(c.extrinsic_index + 3, c.extrinsic_index + 3) =
          base ? CovarianceOr(estimate.p_b_c_covariance, options.extrinsic_translation_sigma_m)
               : Eigen::Matrix3d::Identity() * std::pow(options.extrinsic_translation_sigma_m, 2);
    }
    if (c.td_index >= 0) {
      const bool from_estimate = base && std::isfinite(estimate.td_variance) && estimate.td_variance > 0.0;
      P(c.td_index, c.td_index) = from_estimate ? estimate.td_variance : std::pow(options.td_sigma_s, 2);
    }
    if (c.intrinsics_index >= 0) {
      const std::vector<double> sigmas = {options.focal_sigma_px, options.focal_sigma_px,
                                          options.principal_point_sigma_px, options.principal_point_sigma_px};
      for (int k = 0; k < c.model->num_params(); ++k) {
        const double sigma = k < 4 ? sigmas[k] : options.distortion_sigma;
        P(c.intrinsics_index + k, c.intrinsics_index + k) = sigma * sigma;
      }
    }
  }
}

Status MsckfEstimator::Impl::Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& frames,
                                   const ImuBuffer& imu) {
  if (status != EstimatorStatus::kNotStarted) {
    return Status::Error("msckf Start(): already " + ToString(status) + "; call Reset() first");
  }
  if (estimate.keyframes.empty()) return Status::Error("msckf Start(): the estimate has no keyframe");
  if (!std::isfinite(estimate.td) || !estimate.T_b_c.p().allFinite() || !estimate.T_b_c.q().coeffs().allFinite() ||
      !estimate.bg.allFinite() || !estimate.ba.allFinite()) {
    return Status::Error("msckf Start(): non-finite extrinsic, time offset or biases in the estimate");
  }
  // The oldest keyframe with a tracked frame and IMU from its time on: the filter starts there.
  const KeyframeState* start = nullptr;
  for (const KeyframeState& kf : estimate.keyframes) {
    if (!kf.T_w_b.p().allFinite() || !kf.T_w_b.q().coeffs().allFinite() || !kf.v_w_b.allFinite() ||
        !std::isfinite(kf.t_cam)) {
      return Status::Error("msckf Start(): keyframe at " + Seconds(kf.t_cam) + " is not finite");
    }
    const bool has_frame = std::any_of(frames.begin(), frames.end(), [&](const TrackedFrame& f) {
      return f.camera == 0 && std::abs(f.t - kf.t_cam) < kSameStampTolerance;
    });
    if (start == nullptr && has_frame && imu.Covers(kf.t_cam + estimate.td)) start = &kf;
  }
  if (start == nullptr) {
    return Status::Error("msckf Start(): no keyframe has both its tracked frame and IMU at its time");
  }
  const double t_newest = estimate.keyframes.back().t_cam;

  cameras.clear();
  for (size_t i = 0; i < sensors.cameras.size(); ++i) {
    CameraState c;
    c.T_b_c = i == 0 ? estimate.T_b_c : sensors.cameras[i].T_b_c;
    c.td = i == 0 ? estimate.td : sensors.cameras[i].td;
    StatusOr<std::unique_ptr<CameraModel>> model = sensors.cameras[i].MakeModel();
    if (!model.ok())
      return Status::Error("msckf Start(): camera " + std::to_string(i) + ": " + model.status().message());
    c.model = std::move(model).value();
    cameras.push_back(std::move(c));
  }
  imu_state.t = start->t_cam + estimate.td;
  imu_state.q_w_b = start->T_w_b.q();
  imu_state.p_w_b = start->T_w_b.p();
  imu_state.v_w_b = start->v_w_b;
  imu_state.bg = estimate.bg;
  imu_state.ba = estimate.ba;
  imu_first = imu_state;
  clones.clear();
  tracks.clear();
  frames_without_update = 0;
  InitializeCovariance(estimate);
  status = EstimatorStatus::kTracking;

  // The first frame is cloned in place; the later ones up to the newest keyframe run as usual.
  std::vector<const TrackedFrame*> replay;
  for (const TrackedFrame& f : frames) {
    if (f.t >= start->t_cam - kSameStampTolerance && f.t <= t_newest + kSameStampTolerance) replay.push_back(&f);
  }
  std::stable_sort(replay.begin(), replay.end(),
                   [](const TrackedFrame* a, const TrackedFrame* b) { return a->t < b->t; });
  // The filter starts at a camera-0 frame (the keyframe's).
  while (!replay.empty() && replay.front()->camera != 0) replay.erase(replay.begin());
  for (const TrackedFrame* f : replay) {
    if (Status s = CheckFrame(*f, static_cast<int>(cameras.size())); !s.ok()) {
      Reset();
      return Status::Error("msckf Start(): " + s.message());
    }
  }
  AddClone(replay.front()->t, imu);
  AddObservations(*replay.front());
  previous_base_features = replay.front()->features;
  zero_velocity_updates = 0;
  standstill_frames = 0;
  for (size_t k = 1; k < replay.size(); ++k) {
    StatusOr<EstimatorFrameOutput> out = AddFrame(*replay[k], imu);
    if (!out.ok() && status != EstimatorStatus::kTracking) {
      const std::string message = out.status().message();
      Reset();
      return Status::Error("msckf Start(): replaying the hand-off frames: " + message);
    }
  }
  RestartPropagation(imu);
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// Propagation and cloning.

Status MsckfEstimator::Impl::PropagateTo(double t_imu, const ImuBuffer& imu) {
  const ImuState& linearization = options.first_estimate_jacobians ? imu_first : imu_state;
  StatusOr<msckf::PropagationResult> result =
      msckf::PropagateImu(imu_state, linearization, t_imu, imu, sensors.imu_noise);
  if (!result.ok()) return result.status();
  const int n = dim();
  const Eigen::Matrix<double, kImuDim, kImuDim>& Phi = result->Phi;
  const Eigen::MatrixXd P_ix = Phi * P.topRightCorner(kImuDim, n - kImuDim);
  P.topLeftCorner<kImuDim, kImuDim>() = Phi * P.topLeftCorner<kImuDim, kImuDim>() * Phi.transpose() + result->Q;
  P.topRightCorner(kImuDim, n - kImuDim) = P_ix;
  P.bottomLeftCorner(n - kImuDim, kImuDim) = P_ix.transpose();
  imu_state = result->state;
  imu_first = imu_state;
  return Status::Ok();
}

void MsckfEstimator::Impl::AddClone(double t_cam, const ImuBuffer& imu) {
  const int n = dim();
  // d clone / d state: identity on the IMU pose; eq. 12-13 for td_0 (the clone is the pose at the
  // true t_cam + td_0: rotation Exp(omega dtd) on the right, position v dtd).
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(kCloneDim, n);
  J.block<3, 3>(0, kImuTheta).setIdentity();
  J.block<3, 3>(3, kImuP).setIdentity();
  if (cameras[0].td_index >= 0) {
    const std::optional<ImuSample> sample = imu.SampleAt(imu_state.t);
    CHECK(sample) << "AddClone: the IMU does not cover " << imu_state.t;
    J.block<3, 1>(0, cameras[0].td_index) = sample->gyro - imu_state.bg;
    J.block<3, 1>(3, cameras[0].td_index) = imu_state.v_w_b;
  }
  const Eigen::MatrixXd JP = J * P;
  Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(n + kCloneDim, n + kCloneDim);
  grown.topLeftCorner(n, n) = P;
  grown.bottomLeftCorner(kCloneDim, n) = JP;
  grown.topRightCorner(n, kCloneDim) = JP.transpose();
  grown.bottomRightCorner<kCloneDim, kCloneDim>() = JP * J.transpose();
  P = std::move(grown);
  Clone clone;
  clone.t_cam = t_cam;
  clone.T_w_b = Pose(imu_state.q_w_b, imu_state.p_w_b);
  clone.T_w_b_first = clone.T_w_b;
  clone.index = n;
  clones.push_back(clone);
}

void MsckfEstimator::Impl::MarginalizeOldestClone() {
  const int n = dim();
  const int i = clones.front().index;
  Eigen::MatrixXd reduced(n - kCloneDim, n - kCloneDim);
  const int tail = n - i - kCloneDim;
  reduced.topLeftCorner(i, i) = P.topLeftCorner(i, i);
  reduced.topRightCorner(i, tail) = P.topRightCorner(i, tail);
  reduced.bottomLeftCorner(tail, i) = P.bottomLeftCorner(tail, i);
  reduced.bottomRightCorner(tail, tail) = P.bottomRightCorner(tail, tail);
  P = std::move(reduced);
  clones.erase(clones.begin());
  for (Clone& c : clones) c.index -= kCloneDim;
  // Observations before the new oldest clone can no longer be placed.
  const double oldest = clones.front().t_cam;
  for (auto it = tracks.begin(); it != tracks.end();) {
    std::vector<Observation>& obs = it->second.observations;
    obs.erase(std::remove_if(obs.begin(), obs.end(),
                             [&](const Observation& o) {
                               return o.t_cam + cameras[o.camera].td - td0() < oldest - kSameStampTolerance;
                             }),
              obs.end());
    it = obs.empty() ? tracks.erase(it) : std::next(it);
  }
}

void MsckfEstimator::Impl::Propagate(const ImuBuffer& imu) {
  if (!propagated || imu.empty() || imu.back().t <= propagated->t_imu) return;
  // Mean only, from the newest filter state to the latest sample.
  const double t_end = imu.back().t;
  StatusOr<ImuPreintegration> pre = ImuPreintegration::Create(imu.Slice(imu_state.t, t_end), imu_state.t, t_end,
                                                              sensors.imu_noise, imu_state.bg, imu_state.ba);
  if (!pre.ok()) return;
  const NavState start{imu_state.q_w_b, imu_state.p_w_b, imu_state.v_w_b};
  propagated = PropagatedState{t_end, pre->Predict(start, imu_state.bg, imu_state.ba, GravityWorld())};
}

void MsckfEstimator::Impl::RestartPropagation(const ImuBuffer& imu) {
  propagated = PropagatedState{imu_state.t, NavState{imu_state.q_w_b, imu_state.p_w_b, imu_state.v_w_b}};
  Propagate(imu);
}

// ---------------------------------------------------------------------------------------------
// Features.

void MsckfEstimator::Impl::CorrectInterpolation(const ImuState& previous, const ImuBuffer& imu) {
  for (auto& [key, track] : tracks) {
    if (key.first == 0) continue;
    // Newest first: the observations since the previous base frame.
    for (auto o = track.observations.rbegin(); o != track.observations.rend() && !o->corrected; ++o) {
      const double t_exposure = CameraToImuTime(o->t_cam, cameras[o->camera].td);
      if (t_exposure <= previous.t) break;
      if (t_exposure > imu_state.t) continue;
      StatusOr<Pose> correction =
          msckf::InterpolationCorrection(previous, imu_state, t_exposure, imu, sensors.imu_noise);
      if (!correction.ok()) continue;  // left uncorrected: the plain interpolation
      o->correction = *correction;
      o->corrected = true;
    }
  }
}

void MsckfEstimator::Impl::AddObservations(const TrackedFrame& frame) {
  const int camera = frame.camera;
  for (auto& [key, track] : tracks) {
    if (key.first == camera) track.lost = true;
  }
  for (const FeatureObservation& f : frame.features) {
    Track& track = tracks[{camera, f.id}];
    track.lost = false;
    Observation o;
    o.camera = camera;
    o.t_cam = frame.t;
    o.pixel = f.pixel;
    track.observations.push_back(o);
  }
}

std::vector<TrackKey> MsckfEstimator::Impl::SelectFeatures() const {
  const bool window_full = static_cast<int>(clones.size()) > options.max_clones;
  const double oldest = clones.front().t_cam;
  std::vector<std::pair<size_t, TrackKey>> ready;
  for (const auto& [key, track] : tracks) {
    const size_t n = track.observations.size();
    const bool long_track = static_cast<int>(n) >= options.max_clones;
    const bool sees_oldest =
        window_full && std::any_of(track.observations.begin(), track.observations.end(), [&](const Observation& o) {
          return o.t_cam + cameras[o.camera].td - td0() < clones[1].t_cam - kSameStampTolerance &&
                 o.t_cam + cameras[o.camera].td - td0() >= oldest - kSameStampTolerance;
        });
    if (track.lost || long_track || sees_oldest) ready.emplace_back(n, key);
  }
  std::sort(ready.begin(), ready.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<TrackKey> keys;
  keys.reserve(ready.size());
  for (const auto& [n, key] : ready) keys.push_back(key);
  return keys;
}

std::optional<PoseSource> MsckfEstimator::Impl::FindPoseSource(const Observation& obs) const {
  // The exposure on the base camera's clock.
  const double t = obs.t_cam + cameras[obs.camera].td - td0();
  if (obs.camera == 0) {
    for (size_t j = 0; j < clones.size(); ++j) {
      if (std::abs(clones[j].t_cam - obs.t_cam) < kSameStampTolerance) return PoseSource{static_cast<int>(j)};
    }
    return std::nullopt;
  }
  for (size_t j = 0; j + 1 < clones.size(); ++j) {
    const double t1 = clones[j].t_cam;
    const double t2 = clones[j + 1].t_cam;
    if (t >= t1 && t <= t2) {
      PoseSource s;
      s.first = static_cast<int>(j);
      s.second = static_cast<int>(j + 1);
      s.interval = t2 - t1;
      s.lambda = (t - t1) / s.interval;
      return s;
    }
  }
  return std::nullopt;
}

Pose MsckfEstimator::Impl::PoseAt(const PoseSource& source, bool first_estimate) const {
  auto pose = [&](int j) { return first_estimate ? clones[j].T_w_b_first : clones[j].T_w_b; };
  if (source.second < 0) return pose(source.first);
  return msckf::InterpolatePose(pose(source.first), pose(source.second), source.lambda, nullptr);
}

bool MsckfEstimator::Impl::LinearizeFeature(const Track& track, StackedMeasurement* stacked) {
  std::vector<std::pair<const Observation*, PoseSource>> used;
  for (const Observation& o : track.observations) {
    if (const std::optional<PoseSource> s = FindPoseSource(o)) used.emplace_back(&o, *s);
  }
  if (static_cast<int>(used.size()) < options.min_track_observations) return false;
  ++stacked->candidates;

  std::vector<msckf::TriangulationView> views;
  for (const auto& [o, s] : used) {
    const CameraState& c = cameras[o->camera];
    views.push_back({PoseAt(s, false) * CorrectedExtrinsic(*o, c), c.model.get(), o->pixel});
  }
  msckf::TriangulationOptions topt;
  topt.max_iterations = options.triangulation_max_iterations;
  topt.min_angle_deg = options.min_triangulation_angle_deg;
  topt.min_depth_m = options.min_depth_m;
  topt.max_depth_m = options.max_depth_m;
  topt.max_error_px = options.max_triangulation_error_px;
  const std::optional<Eigen::Vector3d> p_w = msckf::Triangulate(views, topt);
  if (!p_w) return false;

  const int n = dim();
  const int rows = 2 * static_cast<int>(used.size());
  Eigen::MatrixXd H_x = Eigen::MatrixXd::Zero(rows, n);
  Eigen::MatrixXd H_f(rows, 3);
  Eigen::VectorXd r(rows);
  const bool fej = options.first_estimate_jacobians;
  for (size_t k = 0; k < used.size(); ++k) {
    const Observation& o = *used[k].first;
    const PoseSource& s = used[k].second;
    const CameraState& c = cameras[o.camera];
    // The corrected pose PoseAt * correction, written as the interpolated pose with the extrinsic
    // correction * T_b_c: the clone and td Jacobians stay eq. 28's; the extrinsic's translation
    // enters rotated by the correction (below).
    const Pose T_b_c = CorrectedExtrinsic(o, c);
    const int row = 2 * static_cast<int>(k);
    Eigen::Vector2d uv;
    if (!msckf::ProjectPoint(PoseAt(s, false), T_b_c, *c.model, *p_w, &uv, nullptr)) return false;
    r.segment<2>(row) = o.pixel - uv;
    Eigen::Vector2d uv_lin;
    msckf::ProjectionJacobians J;
    if (s.second < 0) {
      if (!msckf::ProjectPoint(PoseAt(s, fej), T_b_c, *c.model, *p_w, &uv_lin, &J)) return false;
      H_x.block<2, kCloneDim>(row, clones[s.first].index) += J.d_pose;
    } else {
      const Clone& c1 = clones[s.first];
      const Clone& c2 = clones[s.second];
      msckf::InterpolatedProjectionJacobians Ji;
      if (!msckf::ProjectInterpolated(fej ? c1.T_w_b_first : c1.T_w_b, fej ? c2.T_w_b_first : c2.T_w_b, s.lambda,
                                      s.interval, T_b_c, *c.model, *p_w, &uv_lin, &Ji)) {
        return false;
      }
      J = Ji.projection;
      H_x.block<2, kCloneDim>(row, c1.index) += Ji.d_clone_1;
      H_x.block<2, kCloneDim>(row, c2.index) += Ji.d_clone_2;
      if (c.td_index >= 0) H_x.block<2, 1>(row, c.td_index) += Ji.d_td_i;
      if (cameras[0].td_index >= 0) H_x.block<2, 1>(row, cameras[0].td_index) -= Ji.d_td_i;
    }
    H_f.middleRows<2>(row) = J.d_point;
    if (o.corrected) J.d_extrinsic.rightCols<3>() *= o.correction.R();
    if (c.extrinsic_index >= 0) H_x.block<2, 6>(row, c.extrinsic_index) += J.d_extrinsic;
    if (c.intrinsics_index >= 0) H_x.block(row, c.intrinsics_index, 2, c.model->num_params()) += J.d_intrinsics;
  }
  msckf::ProjectOutFeature(H_f, &H_x, &r);
  const double chi2 = msckf::MahalanobisSquared(H_x, r, P, options.pixel_sigma);
  if (!(chi2 < ChiSquare(static_cast<int>(r.size())))) {
    ++stacked->gated;
    return false;
  }
  const Eigen::Index old_rows = stacked->H.rows();
  stacked->H.conservativeResize(old_rows + H_x.rows(), n);
  stacked->H.bottomRows(H_x.rows()) = H_x;
  stacked->r.conservativeResize(old_rows + r.size());
  stacked->r.tail(r.size()) = r;
  ++stacked->features;
  return true;
}

double MsckfEstimator::Impl::ChiSquare(int dof) {
  auto it = chi2_table.find(dof);
  if (it == chi2_table.end())
    it = chi2_table.emplace(dof, msckf::ChiSquareQuantile(options.chi2_probability, dof)).first;
  return it->second;
}

StackedMeasurement MsckfEstimator::Impl::Update(const std::vector<TrackKey>& keys) {
  StackedMeasurement stacked;
  stacked.H.resize(0, dim());
  stacked.r.resize(0);
  for (const TrackKey& key : keys) {
    if (options.max_features_per_update > 0 && stacked.features >= options.max_features_per_update) break;
    LinearizeFeature(tracks.at(key), &stacked);
  }
  if (stacked.features == 0) return stacked;
  msckf::CompressMeasurement(&stacked.H, &stacked.r);
  ApplyCorrection(msckf::EkfUpdate(stacked.H, stacked.r, options.pixel_sigma, &P));
  return stacked;
}

void MsckfEstimator::Impl::ApplyCorrection(const Eigen::VectorXd& dx) {
  imu_state.q_w_b = (imu_state.q_w_b * so3::ExpQuaternion(dx.segment<3>(kImuTheta))).normalized();
  imu_state.p_w_b += dx.segment<3>(kImuP);
  imu_state.v_w_b += dx.segment<3>(kImuV);
  imu_state.bg += dx.segment<3>(kImuBg);
  imu_state.ba += dx.segment<3>(kImuBa);
  for (CameraState& c : cameras) {
    if (c.extrinsic_index >= 0) {
      c.T_b_c = Pose(c.T_b_c.q() * so3::ExpQuaternion(dx.segment<3>(c.extrinsic_index)),
                     c.T_b_c.p() + dx.segment<3>(c.extrinsic_index + 3));
    }
    if (c.td_index >= 0) c.td += dx[c.td_index];
    if (c.intrinsics_index >= 0) {
      c.model->set_params(c.model->params() + dx.segment(c.intrinsics_index, c.model->num_params()));
    }
  }
  for (Clone& clone : clones) {
    clone.T_w_b = Pose(clone.T_w_b.q() * so3::ExpQuaternion(dx.segment<3>(clone.index)),
                       clone.T_w_b.p() + dx.segment<3>(clone.index + 3));
  }
}

// ---------------------------------------------------------------------------------------------
// Zero-velocity update.

bool MsckfEstimator::Impl::ZeroVelocityUpdate(const TrackedFrame& frame, double t_previous, const ImuBuffer& imu) {
  const std::optional<double> disparity =
      msckf::MedianPixelDisparity(previous_base_features, frame.features, options.zupt_min_features);
  VLOG(2) << "msckf: frame at " << Seconds(frame.t) << ": camera-0 disparity "
          << (disparity ? std::to_string(*disparity) + " px" : std::string("unknown (too few common features)"));
  if (!disparity || !(*disparity < options.zupt_max_disparity_px)) return false;
  // The samples since the previous base frame; their spacing gives the discrete noise.
  const std::vector<ImuSample> slice = imu.Slice(t_previous, imu_state.t);
  std::vector<ImuSample> samples;
  for (const ImuSample& sample : slice) {
    if (sample.t > t_previous && sample.t <= imu_state.t) samples.push_back(sample);
  }
  if (samples.empty() || slice.size() < 2) return false;
  const double period = (slice.back().t - slice.front().t) / static_cast<double>(slice.size() - 1);
  if (!(period > 0.0)) return false;
  const msckf::ZeroVelocityMeasurement m =
      msckf::MakeZeroVelocityMeasurement(imu_state, samples, sensors.imu_noise, period, options.zupt_velocity_sigma_m_s,
                                         GravityWorld(), options.zupt_imu_noise_scale);
  // Whitened rows over the whole state (the measurement sees the IMU block only).
  const int rows = static_cast<int>(m.residual.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(rows, dim());
  H.leftCols<kImuDim>() = m.sigma.cwiseInverse().asDiagonal() * m.H;
  const Eigen::VectorXd r = m.residual.cwiseQuotient(m.sigma);
  auto it = zupt_chi2_table.find(rows);
  if (it == zupt_chi2_table.end()) {
    it = zupt_chi2_table.emplace(rows, msckf::ChiSquareQuantile(options.zupt_chi2_probability, rows)).first;
  }
  const double chi2 = msckf::MahalanobisSquared(H, r, P, 1.0);
  if (!(chi2 < it->second)) {
    VLOG(1) << "msckf: frame at " << Seconds(frame.t) << " still in the image (disparity " << *disparity
            << " px) but the zero-velocity measurement fails its gate (chi2 " << chi2 << " >= " << it->second
            << "; its velocity rows alone " << msckf::MahalanobisSquared(H.topRows<3>(), r.head<3>(), P, 1.0) << ")";
    return false;
  }
  ApplyCorrection(msckf::EkfUpdate(H, r, 1.0, &P));
  if (standstill_frames == 0) {
    LOG(INFO) << "msckf: standstill at " << Seconds(frame.t) << " (disparity " << *disparity << " px, chi2 " << chi2
              << " of " << rows << " rows): zero-velocity updates, no clones";
  }
  ++standstill_frames;
  ++zero_velocity_updates;
  return true;
}

void MsckfEstimator::Impl::DropObservationsAfterNewestClone() {
  const double newest = clones.back().t_cam;
  for (auto it = tracks.begin(); it != tracks.end();) {
    std::vector<Observation>& obs = it->second.observations;
    obs.erase(std::remove_if(obs.begin(), obs.end(),
                             [&](const Observation& o) {
                               return o.camera != 0 && o.t_cam + cameras[o.camera].td - td0() > newest;
                             }),
              obs.end());
    it = obs.empty() ? tracks.erase(it) : std::next(it);
  }
}

// ---------------------------------------------------------------------------------------------
// Frames.

Status MsckfEstimator::Impl::CheckHealth() {
  const bool finite = imu_state.q_w_b.coeffs().allFinite() && imu_state.p_w_b.allFinite() &&
                      imu_state.v_w_b.allFinite() && imu_state.bg.allFinite() && imu_state.ba.allFinite() &&
                      P.allFinite() && (P.diagonal().array() >= 0.0).all();
  bool calibration_finite = true;
  for (const CameraState& c : cameras) {
    calibration_finite = calibration_finite && c.T_b_c.p().allFinite() && c.T_b_c.q().coeffs().allFinite() &&
                         std::isfinite(c.td) && c.model->params().allFinite();
  }
  if (!finite || !calibration_finite) {
    return Fail(EstimatorFailure::kSolverFailed, "non-finite state or covariance (or a negative variance)");
  }
  if (imu_state.bg.norm() > options.max_gyro_bias) {
    return Fail(EstimatorFailure::kBiasImplausible, "|bg| = " + std::to_string(imu_state.bg.norm()) + " rad/s");
  }
  if (imu_state.ba.norm() > options.max_accel_bias) {
    return Fail(EstimatorFailure::kBiasImplausible, "|ba| = " + std::to_string(imu_state.ba.norm()) + " m/s^2");
  }
  if (frames_without_update > options.max_frames_without_update) {
    return Fail(EstimatorFailure::kTooFewTracks,
                "no feature passed the update for " + std::to_string(frames_without_update) + " frames in a row");
  }
  return Status::Ok();
}

EstimatorFrameOutput MsckfEstimator::Impl::MakeOutput(double t_cam) const {
  EstimatorFrameOutput out;
  out.t_cam = t_cam;
  out.t_imu = imu_state.t;
  out.T_w_b = Pose(imu_state.q_w_b, imu_state.p_w_b);
  out.v_w_b = imu_state.v_w_b;
  out.bg = imu_state.bg;
  out.ba = imu_state.ba;
  for (size_t i = 0; i < cameras.size(); ++i) {
    CameraEstimate c;
    c.camera = static_cast<int>(i);
    c.T_b_c = cameras[i].T_b_c;
    c.td = cameras[i].td;
    if (cameras[i].intrinsics_index >= 0) c.intrinsics = cameras[i].model->params();
    out.cameras.push_back(std::move(c));
  }
  out.pose_covariance = P.topLeftCorner<6, 6>();
  return out;
}

StatusOr<EstimatorFrameOutput> MsckfEstimator::Impl::AddFrame(const TrackedFrame& frame, const ImuBuffer& imu) {
  if (status != EstimatorStatus::kTracking) {
    return Status::Error("msckf AddFrame(): not tracking (" + ToString(status) +
                             (status == EstimatorStatus::kFailed ? ", " + failure_message + "; call Reset()" : "") +
                             ")",
                         status == EstimatorStatus::kFailed ? StatusCode::kFailed : StatusCode::kInvalidArgument);
  }
  if (Status s = CheckFrame(frame, static_cast<int>(cameras.size())); !s.ok()) {
    return Status::Error("msckf AddFrame(): " + s.message());
  }
  if (frame.camera == 0) return AddBaseFrame(frame, imu);
  AddObservations(frame);
  return MakeOutput(clones.back().t_cam);
}

StatusOr<EstimatorFrameOutput> MsckfEstimator::Impl::AddBaseFrame(const TrackedFrame& frame, const ImuBuffer& imu) {
  const auto start_time = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  if (frame.t <= clones.back().t_cam + kSameStampTolerance) {
    return Status::Error("msckf AddFrame(): frame at " + Seconds(frame.t) + " is not after the newest clone at " +
                         Seconds(clones.back().t_cam) + "; ignored");
  }
  const double t_imu = CameraToImuTime(frame.t, td0());
  if (t_imu <= imu_state.t) {
    return Status::Error("msckf AddFrame(): frame at " + Seconds(frame.t) + " maps to IMU time " + Seconds(t_imu) +
                         ", not after the state's; ignored");
  }
  if (imu.empty() || imu.back().t < t_imu) {
    return Status::Error("msckf AddFrame(): IMU up to " + Seconds(t_imu) + " has not arrived (latest " +
                             (imu.empty() ? std::string("none") : Seconds(imu.back().t)) + "); retry later",
                         StatusCode::kUnavailable);
  }
  if (!imu.Covers(imu_state.t)) {
    return Fail(EstimatorFailure::kImuGap, "the IMU buffer no longer holds the state's time " + Seconds(imu_state.t));
  }
  if (const double gap = imu.LongestGap(imu_state.t, t_imu); gap > options.max_imu_gap_s) {
    return Fail(EstimatorFailure::kImuGap, "no IMU for " + Seconds(gap) + " before the frame at " + Seconds(frame.t));
  }
  const ImuState previous = imu_state;
  if (Status s = PropagateTo(t_imu, imu); !s.ok()) return Status::Error("msckf AddFrame(): " + s.message());
  if (options.zupt_enabled && ZeroVelocityUpdate(frame, previous.t, imu)) {
    // A standstill: no clone, the frame's features are not stored (see MsckfOptions::zupt_enabled),
    // nor the other cameras' since the newest clone (they would pile up while standing).
    previous_base_features = frame.features;
    DropObservationsAfterNewestClone();
    frames_without_update = 0;
    if (Status s = CheckHealth(); !s.ok()) return s;
    EstimatorFrameOutput out = MakeOutput(frame.t);
    RestartPropagation(imu);
    out.solve_ms = MsSince(start_time);
    out.solve_cpu_ms = CpuMsSince(cpu_start);
    out.total_ms = out.solve_ms;
    return out;
  }
  if (standstill_frames > 0) {
    LOG(INFO) << "msckf: moving again at " << Seconds(frame.t) << " after " << standstill_frames
              << " zero-velocity updates";
    standstill_frames = 0;
  }
  previous_base_features = frame.features;
  CorrectInterpolation(previous, imu);
  AddClone(frame.t, imu);
  AddObservations(frame);

  const std::vector<TrackKey> ready = SelectFeatures();
  const StackedMeasurement stacked = Update(ready);
  for (const TrackKey& key : ready) tracks.erase(key);

  if (stacked.features > 0) {
    frames_without_update = 0;
  } else if (stacked.candidates > 0 || frame.features.empty()) {
    ++frames_without_update;
  }
  bool marginalized = false;
  double marginalization_ms = 0.0;
  if (static_cast<int>(clones.size()) > options.max_clones) {
    const auto marg_start = std::chrono::steady_clock::now();
    MarginalizeOldestClone();
    marginalized = true;
    marginalization_ms = MsSince(marg_start);
  }
  if (Status s = CheckHealth(); !s.ok()) return s;
  EstimatorFrameOutput out = MakeOutput(frame.t);
  out.marginalization = marginalized ? MarginalizationKind::kOldest : MarginalizationKind::kNone;
  out.marginalization_ms = marginalization_ms;
  out.num_landmarks = stacked.features;
  out.num_outliers_removed = stacked.gated;
  RestartPropagation(imu);
  // The filter's whole step (propagation, cloning, update, marginalization) is its "solve".
  out.solve_ms = MsSince(start_time);
  out.solve_cpu_ms = CpuMsSince(cpu_start);
  out.total_ms = out.solve_ms;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Public API.

StatusOr<MsckfEstimator> MsckfEstimator::Create(const MsckfOptions& options, const MsckfSensors& sensors) {
  if (Status s = options.Validate(); !s.ok()) return Status::Error("msckf options: " + s.message());
  if (Status s = sensors.Validate(); !s.ok()) return s;
  return MsckfEstimator(std::make_unique<Impl>(options, sensors));
}

MsckfEstimator::MsckfEstimator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MsckfEstimator::MsckfEstimator(MsckfEstimator&&) noexcept = default;
MsckfEstimator& MsckfEstimator::operator=(MsckfEstimator&&) noexcept = default;
MsckfEstimator::~MsckfEstimator() = default;

Status MsckfEstimator::Start(const InitEstimate& estimate, const std::vector<TrackedFrame>& frames,
                             const ImuBuffer& imu) {
  return impl_->Start(estimate, frames, imu);
}

StatusOr<EstimatorFrameOutput> MsckfEstimator::AddFrame(const TrackedFrame& frame, const ImuBuffer& imu) {
  return impl_->AddFrame(frame, imu);
}

void MsckfEstimator::Propagate(const ImuBuffer& imu) {
  if (impl_->status == EstimatorStatus::kTracking) impl_->Propagate(imu);
}

EstimatorStatus MsckfEstimator::status() const { return impl_->status; }
EstimatorFailure MsckfEstimator::failure() const { return impl_->failure; }
const std::string& MsckfEstimator::failure_message() const { return impl_->failure_message; }
const std::optional<PropagatedState>& MsckfEstimator::propagated() const { return impl_->propagated; }
double MsckfEstimator::RequiredImuTime(int camera, double t_cam) const {
  CHECK(camera >= 0 && camera < max_cameras()) << "RequiredImuTime: no camera " << camera;
  const double td = impl_->cameras.empty() ? impl_->sensors.cameras[camera].td : impl_->cameras[camera].td;
  return CameraToImuTime(t_cam, td);
}
int MsckfEstimator::max_cameras() const { return static_cast<int>(impl_->sensors.cameras.size()); }
void MsckfEstimator::Reset() { impl_->Reset(); }

std::optional<MsckfSnapshot> MsckfEstimator::Snapshot() const {
  const Impl& m = *impl_;
  if (m.status != EstimatorStatus::kTracking) return std::nullopt;
  MsckfSnapshot s;
  s.t_imu = m.imu_state.t;
  s.T_w_b = Pose(m.imu_state.q_w_b, m.imu_state.p_w_b);
  s.v_w_b = m.imu_state.v_w_b;
  s.bg = m.imu_state.bg;
  s.ba = m.imu_state.ba;
  for (const CameraState& c : m.cameras) {
    s.T_b_c.push_back(c.T_b_c);
    s.td.push_back(c.td);
    s.intrinsics.push_back(c.model->params());
  }
  s.pose_covariance = m.P.topLeftCorner<6, 6>();
  s.num_clones = static_cast<int>(m.clones.size());
  s.zero_velocity_updates = m.zero_velocity_updates;
  s.state_dim = m.dim();
  return s;
}

}  // namespace vio
