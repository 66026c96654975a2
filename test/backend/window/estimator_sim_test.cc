// The sliding-window estimator on Huang et al.'s simulated circle (feature level, 1 px noise,
// IMU noise and bias random walk): from a hand-off with a wrong extrinsic and time offset it
// tracks the trajectory and recovers the calibration.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sim_circle.h"

namespace vio {
namespace {

using estimator_bench::SimRun;
using estimator_bench::SimRunOptions;

const estimator_test::CircleData& Circle() { return estimator_test::SimulatedCircle(/*seed=*/3); }

EstimatorSensors Sensors(const sim::SimulatedSequence& seq) {
  EstimatorSensors sensors;
  sensors.cameras = {seq.truth.cameras[0]};
  sensors.imu_noise = seq.truth.imu.noise;
  return sensors;
}

SimRun RunCircle(const BackendOptions& options, const SimRunOptions& run_options = {}) {
  const estimator_test::CircleData& d = Circle();
  StatusOr<SlidingWindowEstimator> estimator = SlidingWindowEstimator::Create(options, Sensors(d.sequence));
  CHECK(estimator.ok()) << estimator.status().message();
  const InitEstimate handoff = estimator_bench::TruthHandoff(d.sequence, d.frames, run_options);
  return estimator_bench::RunEstimator(&*estimator, d.sequence, d.frames, handoff);
}

// The run tracked every frame and ends with the calibration near the truth (bounds in the comment
// of RecoversExtrinsicAndTimeOffset).
void ExpectTracksAndCalibrates(const SimRun& run, const char* label, double max_ate_m) {
  ASSERT_EQ(run.final_status, EstimatorStatus::kTracking) << run.last_error;
  EXPECT_EQ(run.rejected_frames, 0) << run.last_error;
  ASSERT_GT(run.frames.size(), 300u);
  const CameraEstimate& last = run.frames.back().output.camera0();
  const double ate = estimator_bench::AlignedAte(run.frames);
  const double td_err_ms = std::abs(last.td - run.td_true) * 1e3;
  const double rot_err_deg = estimator_bench::RotationErrorDeg(last.T_b_c, run.T_b_c_true);
  const double trans_err_m = (last.T_b_c.p() - run.T_b_c_true.p()).norm();
  std::printf("%s: frames %zu ATE %.4f m td err %.3f ms rot err %.3f deg trans err %.4f m\n", label, run.frames.size(),
              ate, td_err_ms, rot_err_deg, trans_err_m);
  EXPECT_LT(ate, max_ate_m);
  EXPECT_LT(td_err_ms, 1.5);
  EXPECT_LT(rot_err_deg, 0.3);
  EXPECT_LT(trans_err_m, 0.025);
}

// Hand-off errors: extrinsic 2 deg and 5 cm, time offset 20 ms (SimRunOptions defaults). Defaults,
// so frames after a non-keyframe refine only the newest state (motion_only_non_keyframes).
// Measured (seed 3, Release, deterministic options): ATE 0.0334 m, td error 0.17 ms, rotation
// 0.09 deg, translation 0.2 cm; solving the whole window at every frame (next test) 0.0205 m,
// 0.19 ms, 0.10 deg, 1.6 cm. The ATE of one seed scatters: over seeds 3-10 the full solve gives
// 0.021-0.063 m (mean 0.035 m), hence its bound; the calibration bounds leave 1.5-8x margin and stay
// far below the hand-off errors.
TEST(EstimatorSim, RecoversExtrinsicAndTimeOffset) {
  const SimRun run = RunCircle(estimator_bench::DeterministicOptions());
  ExpectTracksAndCalibrates(run, "motion-only after non-keyframes", 0.065);
  ASSERT_FALSE(run.frames.empty());

  // Both marginalization branches ran, the window stayed bounded and every output is finite. A
  // frame after a non-keyframe (kSecondNewest) refines its own state only, so the calibration
  // comes out of it exactly as it went in; every whole-window solve (kOldest) moves it.
  int oldest = 0, second_newest = 0, oldest_moving_calibration = 0;
  for (size_t k = 0; k < run.frames.size(); ++k) {
    const EstimatorFrameOutput& out = run.frames[k].output;
    ASSERT_TRUE(out.T_w_b.p().allFinite() && out.v_w_b.allFinite() && std::isfinite(out.camera0().td));
    EXPECT_LE(out.num_landmarks, BackendOptions().estimator.max_landmarks);
    if (k == 0) continue;
    const CameraEstimate& before = run.frames[k - 1].output.camera0();
    const bool unchanged = out.camera0().td == before.td && out.camera0().T_b_c.p() == before.T_b_c.p() &&
                           out.camera0().T_b_c.q().coeffs() == before.T_b_c.q().coeffs();
    if (out.marginalization == MarginalizationKind::kSecondNewest) {
      ++second_newest;
      EXPECT_TRUE(unchanged) << "frame " << k << ": a motion-only frame moved the calibration";
    } else if (out.marginalization == MarginalizationKind::kOldest) {
      ++oldest;
      oldest_moving_calibration += unchanged ? 0 : 1;
    }
  }
  EXPECT_GT(oldest, 100);
  EXPECT_GT(second_newest, 100);
  EXPECT_EQ(oldest_moving_calibration, oldest);
  // The hand-off's states are true and no measurement observes the world yaw or position: the
  // window must not wander along them. Measured: heading error 90th percentile 0.19 deg (0.30 deg
  // solving the whole window at every frame, 1.01 deg with the oldest state's position and yaw
  // left free in the solves).
  std::vector<double> heading_err_deg;
  for (const auto& f : run.frames) {
    const Eigen::Matrix3d R_err =
        f.output.T_w_b.q().toRotationMatrix() * f.T_w_b_true.q().toRotationMatrix().transpose();
    heading_err_deg.push_back(std::abs(std::atan2(R_err(1, 0), R_err(0, 0))) * 180.0 / M_PI);
  }
  std::sort(heading_err_deg.begin(), heading_err_deg.end());
  const double heading_p90 = heading_err_deg[heading_err_deg.size() * 9 / 10];
  std::printf("heading error p90 %.3f deg\n", heading_p90);
  EXPECT_LT(heading_p90, 0.7);

  // Over the last quarter the calibration has settled: no frame far from the truth.
  for (size_t k = 3 * run.frames.size() / 4; k < run.frames.size(); ++k) {
    EXPECT_LT(std::abs(run.frames[k].output.camera0().td - run.td_true), 3e-3) << k;
  }
}

// motion_only_non_keyframes: false, VINS-Mono's schedule: the whole window at every frame, the
// keyframe decision after the solve (bounds and measurements in the comment above).
TEST(EstimatorSim, WholeWindowSolveAtEveryFrameRecoversTheCalibrationToo) {
  BackendOptions options = estimator_bench::DeterministicOptions();
  options.estimator.motion_only_non_keyframes = false;
  const SimRun run = RunCircle(options);
  ExpectTracksAndCalibrates(run, "whole window every frame", 0.04);
  int second_newest = 0, calibration_moved = 0;
  for (size_t k = 1; k < run.frames.size(); ++k) {
    const EstimatorFrameOutput& out = run.frames[k].output;
    if (out.marginalization != MarginalizationKind::kSecondNewest) continue;
    ++second_newest;
    calibration_moved += out.camera0().td != run.frames[k - 1].output.camera0().td;
  }
  EXPECT_GT(second_newest, 10);
  EXPECT_EQ(calibration_moved, second_newest);
}

}  // namespace
}  // namespace vio
