#pragma once
// Simulated data for the initializer tests: Huang et al.'s circle at feature level.

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/draw_vector.h"
#include "vio/core/so3.h"
#include "vio/initializer/initializer.h"
#include "vio/initializer/types.h"
#include "vio/sim/simulator.h"
#include "vio/sim/tracked_frames.h"

namespace vio::test {

inline sim::SimulatedSequence HuangSequence(double td_s, uint64_t seed) {
  StatusOr<sim::SimulatedSequence> sequence = sim::SimulateFeatures(sim::HuangCircleScenario(td_s, seed));
  CHECK(sequence.ok()) << sequence.status().message();
  return std::move(sequence).value();
}

/// Huang et al.'s circle with feature tracks like the frontend's on rendered images: at most 150
/// features per frame with 0.3 px noise (instead of 500 with 1 px).
inline sim::SimulatedSequence RealisticTrackSequence(double td_s, uint64_t seed) {
  sim::Scenario scenario = sim::HuangCircleScenario(td_s, seed);
  scenario.features.max_per_frame = 150;
  scenario.features.pixel_noise_sigma = 0.3;
  StatusOr<sim::SimulatedSequence> sequence = sim::SimulateFeatures(scenario);
  CHECK(sequence.ok()) << sequence.status().message();
  return std::move(sequence).value();
}

/// Up-to-scale keyframe poses from the true camera poses: every `step`-th frame of camera 0 from
/// time `start_s` (camera clock), expressed in the first keyframe's camera frame, positions
/// multiplied by `sfm_scale`, with Gaussian noise on rotation (rad) and position (SfM units).
inline std::vector<CameraKeyframe> TruthKeyframes(const sim::SimulatedSequence& seq, double start_s, int count,
                                                  int step, double sfm_scale, double rot_sigma, double pos_sigma,
                                                  uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const std::vector<const sim::FeatureFrame*> frames = seq.CameraFrames(0);
  std::vector<CameraKeyframe> keyframes;
  Pose T_c0_w;
  for (size_t i = 0; i < frames.size() && static_cast<int>(keyframes.size()) < count; ++i) {
    const double t = seq.ToSeconds(frames[i]->t_ns);
    if (t < start_s) continue;
    if (!keyframes.empty() && (i % step) != 0) continue;
    if (keyframes.empty()) T_c0_w = frames[i]->T_w_c.Inverse();
    const Pose T_c0_c = T_c0_w * frames[i]->T_w_c;
    const Eigen::Vector3d dphi = vio::DrawVector<3>(normal, rng);
    const Eigen::Vector3d dp = vio::DrawVector<3>(normal, rng);
    const bool first = keyframes.empty();
    CameraKeyframe kf;
    kf.t_cam = t;
    kf.T_c0_c = first
                    ? Pose()
                    : Pose(T_c0_c.q() * so3::ExpQuaternion(rot_sigma * dphi), sfm_scale * T_c0_c.p() + pos_sigma * dp);
    keyframes.push_back(kf);
  }
  return keyframes;
}

/// Gravity in the first keyframe's camera frame.
inline Eigen::Vector3d TrueGravityC0(const sim::SimulatedSequence& seq, double start_s) {
  for (const sim::FeatureFrame* f : seq.CameraFrames(0)) {
    if (seq.ToSeconds(f->t_ns) >= start_s) return f->T_w_c.q().conjugate() * GravityWorld();
  }
  return Eigen::Vector3d::Zero();
}

/// Readable name of a (time offset, seed) test case for gtest, e.g. td_plus50ms_seed11.
/// The initializer's sensors for camera 0 and the IMU of a simulated sequence.
inline InitializerSensors SimSensors(const sim::SimulatedSequence& seq) {
  InitializerSensors sensors;
  sensors.cameras = {seq.truth.cameras[0]};
  // No prior: identity extrinsic guess, td guess 0.
  sensors.cameras[0].T_b_c = Pose();
  sensors.cameras[0].td = 0.0;
  sensors.imu_noise = seq.truth.imu.noise;
  return sensors;
}

inline std::string TdSeedName(double td_s, uint64_t seed) {
  const long td_ms = std::lround(td_s * 1e3);
  return std::string("td_") + (td_ms < 0 ? "minus" : "plus") + std::to_string(std::labs(td_ms)) + "ms_seed" +
         std::to_string(seed);
}

inline double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

inline double RotationErrorDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return so3::AngularDistance(a, b) * 180.0 / M_PI;
}

}  // namespace vio::test
