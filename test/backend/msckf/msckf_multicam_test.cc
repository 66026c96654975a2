// The MSCKF with two asynchronous cameras on the feature-level simulated circle: camera 1 looks
// 40 deg to the side of camera 0, its stamps fall 25 ms after camera 0's, it has its own td, and
// its exposures are placed between the bounding camera-0 clones by SO(3) x R3 interpolation.
// From a perturbed calibration of camera 1 the filter tracks and calibrates both cameras.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "sim_run.h"
#include "vio/core/so3.h"
#include "vio/msckf/msckf.h"

namespace vio {
namespace {

using estimator_bench::SimRun;
using estimator_bench::SimRunOptions;

constexpr double kTd0 = 0.03;         // s
constexpr double kTd1 = 0.036;        // s: camera 1's own offset
constexpr double kPhase1 = 0.025;     // s after camera 0's stamps
constexpr double kSideAngleDeg = 40;  // camera 1's yaw away from camera 0

struct Rig {
  sim::SimulatedSequence sequence;
  std::vector<TrackedFrame> frames;  ///< both cameras, in stamp order (camera 0 first on ties)
};

Rig TwoCameraCircle(uint64_t seed, bool with_camera1) {
  sim::Scenario scenario = sim::HuangCircleScenario(kTd0, seed);
  scenario.trajectory.circle.duration_s = 20.0;
  scenario.trajectory.circle.laps = 1.0;
  scenario.features.max_per_frame = 100;
  sim::SimCamera cam1 = scenario.cameras[0];
  cam1.calibration.name = "cam1";
  cam1.calibration.T_b_c = scenario.cameras[0].calibration.T_b_c *
                           Pose(so3::ExpQuaternion(Eigen::Vector3d(0.0, kSideAngleDeg * M_PI / 180.0, 0.0)),
                                Eigen::Vector3d(0.1, 0.0, 0.02));
  cam1.calibration.td = kTd1;
  cam1.phase_s = kPhase1;
  scenario.cameras.push_back(cam1);
  StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario);
  CHECK(seq.ok()) << seq.status().message();
  Rig rig{std::move(seq).value(), {}};
  for (int c = 0; c < (with_camera1 ? 2 : 1); ++c) {
    for (TrackedFrame f : sim::ToTrackedFrames(rig.sequence, c, sim::PixelSource::kNoisy)) {
      f.camera = c;
      for (FeatureObservation& o : f.features) o.camera = c;
      rig.frames.push_back(std::move(f));
    }
  }
  std::stable_sort(rig.frames.begin(), rig.frames.end(),
                   [](const TrackedFrame& a, const TrackedFrame& b) { return a.t < b.t; });
  return rig;
}

struct Result {
  SimRun run;
  MsckfSnapshot final_state;
};

Result RunRig(const Rig& rig, bool with_camera1) {
  MsckfSensors sensors;
  sensors.cameras = {rig.sequence.truth.cameras[0]};
  if (with_camera1) {
    // Camera 1 starts 2 deg, 3 cm and 10 ms off.
    CameraCalibration cam1 = rig.sequence.truth.cameras[1];
    cam1.T_b_c = Pose(cam1.T_b_c.q() * so3::ExpQuaternion(Eigen::Vector3d(0.02, -0.025, 0.015)),
                      cam1.T_b_c.p() + Eigen::Vector3d(0.02, -0.02, 0.01));
    cam1.td += 0.01;
    sensors.cameras.push_back(cam1);
  }
  sensors.imu_noise = rig.sequence.truth.imu.noise;
  MsckfOptions options;
  options.estimate_intrinsics = false;
  StatusOr<MsckfEstimator> filter = MsckfEstimator::Create(options, sensors);
  CHECK(filter.ok()) << filter.status().message();
  SimRunOptions run_options;  // camera 0: 2 deg, 5 cm, 20 ms off
  std::vector<TrackedFrame> camera0;
  for (const TrackedFrame& f : rig.frames) {
    if (f.camera == 0) camera0.push_back(f);
  }
  const InitEstimate handoff = estimator_bench::TruthHandoff(rig.sequence, camera0, run_options);
  Result r;
  r.run = estimator_bench::RunEstimator(&*filter, rig.sequence, rig.frames, handoff);
  if (filter->Snapshot()) r.final_state = *filter->Snapshot();
  return r;
}

// Measured (seed 2, Release, with the IMU's interpolation correction): camera 1 ends at 0.05 deg,
// 0.9 cm, 0.40 ms from the truth (from 2 deg, 3 cm, 10 ms), camera 0's td at 0.41 ms; ATE 0.015 m
// with both cameras, 0.054 m with camera 0 alone.
TEST(MsckfMultiCamera, AsynchronousSecondCameraIsInterpolatedAndCalibrated) {
  const Rig rig = TwoCameraCircle(/*seed=*/2, /*with_camera1=*/true);
  const Result both = RunRig(rig, true);
  ASSERT_EQ(both.run.final_status, EstimatorStatus::kTracking) << both.run.last_error;
  EXPECT_EQ(both.run.rejected_frames, 0) << both.run.last_error;
  ASSERT_GT(both.run.frames.size(), 300u);
  const CameraCalibration& truth1 = rig.sequence.truth.cameras[1];
  const double rot1 = estimator_bench::RotationErrorDeg(both.final_state.T_b_c[1], truth1.T_b_c);
  const double trans1 = (both.final_state.T_b_c[1].p() - truth1.T_b_c.p()).norm();
  const double td1_ms = std::abs(both.final_state.td[1] - truth1.td) * 1e3;
  const double td0_ms = std::abs(both.final_state.td[0] - kTd0) * 1e3;
  const Rig mono_rig = TwoCameraCircle(/*seed=*/2, /*with_camera1=*/false);
  const Result mono = RunRig(mono_rig, false);
  ASSERT_EQ(mono.run.final_status, EstimatorStatus::kTracking) << mono.run.last_error;
  const double ate_both = estimator_bench::AlignedAte(both.run.frames);
  const double ate_mono = estimator_bench::AlignedAte(mono.run.frames);
  std::printf(
      "camera 1: rotation %.3f deg, translation %.4f m, td %.3f ms; camera 0 td %.3f ms; ATE two cameras %.4f m, "
      "camera 0 alone %.4f m\n",
      rot1, trans1, td1_ms, td0_ms, ate_both, ate_mono);
  EXPECT_LT(rot1, 0.5);
  EXPECT_LT(trans1, 0.015);
  EXPECT_LT(td1_ms, 2.0);
  EXPECT_LT(td0_ms, 1.0);
  EXPECT_LT(ate_both, 0.05);
  EXPECT_LT(ate_both, ate_mono);
}

}  // namespace
}  // namespace vio
