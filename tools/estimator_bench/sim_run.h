#pragma once
// Runs an estimator (the sliding window or the MSCKF) on a feature-level simulated sequence: used by
// vio_estimator_bench and by the estimator tests (test/backend/estimator_*_test.cc), so both
// exercise the same data path.
//
// The hand-off is built from the simulator's truth as the initializer would deliver it: keyframe
// states at IMU time t_cam + td_est, landmarks from the true points with noise, and a perturbed
// extrinsic and time offset; the estimator then has to recover the calibration.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/backend/estimator.h"
#include "vio/core/draw_vector.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/so3.h"
#include "vio/sim/simulator.h"
#include "vio/sim/tracked_frames.h"

namespace vio::estimator_bench {

struct SimRunOptions {
  double start_s = 1.0;        ///< camera-clock time of the first hand-off keyframe (s)
  int handoff_keyframes = 10;  ///< keyframes handed over
  int handoff_step = 2;        ///< every step-th camera frame is a hand-off keyframe
  double extrinsic_rotation_error_deg = 2.0;
  double extrinsic_translation_error_m = 0.05;
  double td_error_s = 0.02;      ///< td handed over = truth + this
  double point_noise_m = 0.05;   ///< std per axis of the handed-over landmark positions
  double bias_error_gyro = 0.0;  ///< rad/s per axis added to the true initial gyro bias
  uint64_t seed = 7;
};

/// Defaults with the solver bounded by iterations only (no wall-clock cap): runs repeat exactly
/// however loaded the machine is (used by the tests).
inline BackendOptions DeterministicOptions() {
  BackendOptions options;
  options.estimator.max_solver_time_s = 0.0;
  return options;
}

/// Per-frame record of a run.
struct SimRunFrame {
  EstimatorFrameOutput output;
  Pose T_w_b_true;  ///< truth at output.t_imu
};

struct SimRun {
  std::vector<SimRunFrame> frames;
  int rejected_frames = 0;
  std::string last_error;
  EstimatorStatus final_status = EstimatorStatus::kNotStarted;
  Pose T_b_c_true;
  double td_true = 0.0;
  Pose T_b_c_handoff;
  double td_handoff = 0.0;
};

/// Every frame of camera 0 as the frontend would deliver it (noisy pixels, backward-difference
/// velocities).
inline std::vector<TrackedFrame> TrackedFrames(const sim::SimulatedSequence& seq) {
  return sim::ToTrackedFrames(seq, 0, sim::PixelSource::kNoisy);
}

/// The hand-off: the chosen keyframes with true states at t_cam + td_est, perturbed calibration.
inline InitEstimate TruthHandoff(const sim::SimulatedSequence& seq, const std::vector<TrackedFrame>& frames,
                                 const SimRunOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const CameraCalibration& cam = seq.truth.cameras[0];
  InitEstimate e;
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -0.6, 0.4).normalized();
  const Eigen::Vector3d dp = Eigen::Vector3d(0.6, 0.7, -0.4).normalized() * o.extrinsic_translation_error_m;
  e.T_b_c = Pose(cam.T_b_c.q() * so3::ExpQuaternion(axis * o.extrinsic_rotation_error_deg * M_PI / 180.0),
                 cam.T_b_c.p() + dp);
  e.td = cam.td + o.td_error_s;
  e.bg = seq.bg0 + Eigen::Vector3d::Constant(o.bias_error_gyro);
  e.ba = seq.ba0;
  e.scale = 1.0;
  // What a consistent initializer would report for errors of this size (at least 1 mm / 0.1 deg / 1 ms).
  const double rot_sigma = std::max(o.extrinsic_rotation_error_deg, 0.1) * M_PI / 180.0;
  const double trans_sigma = std::max(o.extrinsic_translation_error_m, 0.001);
  const double td_sigma = std::max(std::abs(o.td_error_s), 0.001);
  e.R_b_c_covariance = Eigen::Matrix3d::Identity() * rot_sigma * rot_sigma;
  e.p_b_c_covariance = Eigen::Matrix3d::Identity() * trans_sigma * trans_sigma;
  e.td_variance = td_sigma * td_sigma;
  for (size_t i = 0; i < frames.size() && static_cast<int>(e.keyframes.size()) < o.handoff_keyframes; ++i) {
    if (frames[i].t < o.start_s) continue;
    if (!e.keyframes.empty() && (i % o.handoff_step) != 0) continue;
    const sim::TrajectoryState s = seq.trajectory->Evaluate(frames[i].t + e.td);
    e.keyframes.push_back(KeyframeState{frames[i].t, s.T_w_b, s.v_w_b});
    for (const FeatureObservation& f : frames[i].features) {
      if (e.points_w.count(f.id)) continue;
      e.points_w[f.id] = seq.landmarks[f.id].p_w + o.point_noise_m * DrawVector<3>(normal, rng);
    }
  }
  return e;
}

/// Rigid (no scale) alignment of the estimated positions to the truth, then the RMSE (m).
inline double AlignedAte(const std::vector<SimRunFrame>& frames, size_t first = 0) {
  if (frames.size() < first + 3) return 0.0;
  const int n = static_cast<int>(frames.size() - first);
  Eigen::Matrix3Xd est(3, n), truth(3, n);
  for (int i = 0; i < n; ++i) {
    est.col(i) = frames[first + i].output.T_w_b.p();
    truth.col(i) = frames[first + i].T_w_b_true.p();
  }
  const Eigen::Matrix4d T = Eigen::umeyama(est, truth, false);
  const Eigen::Matrix3Xd aligned = (T.topLeftCorner<3, 3>() * est).colwise() + T.topRightCorner<3, 1>();
  return std::sqrt((aligned - truth).colwise().squaredNorm().mean());
}

/// Feeds the IMU and every frame after the hand-off; stops at the first failure.
/// `on_frame` (optional) sees every output as it is produced.
template <typename OnFrame>
SimRun RunEstimator(Estimator* estimator, const sim::SimulatedSequence& seq, const std::vector<TrackedFrame>& frames,
                    const InitEstimate& handoff, OnFrame&& on_frame) {
  SimRun run;
  run.T_b_c_true = seq.truth.cameras[0].T_b_c;
  run.td_true = seq.truth.cameras[0].td;
  run.T_b_c_handoff = handoff.T_b_c;
  run.td_handoff = handoff.td;
  const std::vector<ImuSample> imu = seq.ImuSamples();
  size_t next_imu = 0;
  ImuBuffer buffer;  // the run's IMU, read by the estimator
  auto feed_imu_until = [&](double t) {
    while (next_imu < imu.size() && imu[next_imu].t <= t) {
      const Status s = buffer.Add(imu[next_imu++]);
      if (!s.ok()) run.last_error = s.message();
    }
    if (next_imu < imu.size()) {
      const Status s = buffer.Add(imu[next_imu++]);  // one sample past t brackets it
      if (!s.ok()) run.last_error = s.message();
    }
    estimator->Propagate(buffer);
  };
  feed_imu_until(handoff.keyframes.back().t_cam + handoff.td);
  const Status started = estimator->Start(handoff, frames, buffer);
  if (!started.ok()) {
    run.last_error = started.message();
    run.final_status = estimator->status();
    return run;
  }
  for (const TrackedFrame& frame : frames) {
    if (frame.t <= handoff.keyframes.back().t_cam) continue;
    feed_imu_until(estimator->RequiredImuTime(frame.camera, frame.t));
    StatusOr<EstimatorFrameOutput> out = estimator->AddFrame(frame, buffer);
    if (!out.ok()) {
      ++run.rejected_frames;
      run.last_error = out.status().message();
      if (estimator->status() != EstimatorStatus::kTracking) break;
      continue;
    }
    if (frame.camera != 0) continue;  // only stores its observations: the state is the last one's
    SimRunFrame f{*out, seq.trajectory->T_w_b(out->t_imu)};
    on_frame(f);
    run.frames.push_back(f);
  }
  run.final_status = estimator->status();
  return run;
}

inline SimRun RunEstimator(Estimator* estimator, const sim::SimulatedSequence& seq,
                           const std::vector<TrackedFrame>& frames, const InitEstimate& handoff) {
  return RunEstimator(estimator, seq, frames, handoff, [](const SimRunFrame&) {});
}

/// Calibration errors of an output against the truth of the run.
inline double RotationErrorDeg(const Pose& a, const Pose& b) {
  return so3::AngularDistance(a.q(), b.q()) * 180.0 / M_PI;
}

}  // namespace vio::estimator_bench
