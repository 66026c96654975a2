// The whole initializer (SfM included) on feature-level simulated data: Huang et al.'s protocol and
// degenerate motions.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim_fixture.h"
#include "test_util.h"
#include "vio/core/covariance.h"
#include "vio/core/imu_buffer.h"
#include "vio/initializer/initializer.h"

namespace vio {
namespace {

using test::AngleDeg;
using test::RotationErrorDeg;

struct RunOutcome {
  InitResult result;
  double t_start = 0.0;
};

// Feeds camera 0 and the IMU from `start_s` (camera clock) in time order until done or the end.
RunOutcome RunInitializer(const sim::SimulatedSequence& seq, double start_s, const InitializerOptions& options,
                          bool noisy) {
  const CameraCalibration& cam = seq.truth.cameras[0];
  std::unique_ptr<CameraModel> camera = std::move(cam.MakeModel()).value();
  const InitializerSensors sensors = test::SimSensors(seq);
  StatusOr<Initializer> init = Initializer::Create(options, sensors);
  CHECK(init.ok()) << init.status().message();
  const std::vector<ImuSample> imu = seq.ImuSamples();
  size_t next_imu = 0;
  ImuBuffer buffer;
  RunOutcome outcome;
  outcome.t_start = start_s;
  for (const sim::FeatureFrame* frame : seq.CameraFrames(0)) {
    const double t = seq.ToSeconds(frame->t_ns);
    if (t < start_s) continue;
    // The IMU up to the frame's stamp: a real driver delivers both clocks as they come.
    while (next_imu < imu.size() && imu[next_imu].t <= t) {
      if (imu[next_imu].t >= start_s - 0.5) {
        EXPECT_TRUE(buffer.Add(imu[next_imu]).ok());
      }
      ++next_imu;
    }
    EXPECT_TRUE(init->AddFrame(sim::ToTrackedFrame(seq, *frame, *camera,
                                                   noisy ? sim::PixelSource::kNoisy : sim::PixelSource::kIdeal),
                               buffer)
                    .ok());
    if (init->done()) break;
  }
  outcome.result = init->result();
  return outcome;
}

struct PipelineCase {
  double td;
  uint64_t seed;
};

void PrintTo(const PipelineCase& c, std::ostream* os) { *os << test::TdSeedName(c.td, c.seed); }

InitializerOptions TestOptions() {
  InitializerOptions options;
  options.convergence.max_data_time_s = 12.0;
  return options;
}

class HuangProtocol : public ::testing::TestWithParam<PipelineCase> {};

struct HandOffErrors {
  double rot_deg = 0.0, td_ms = 0.0, trans_m = 0.0, scale_pct = 0.0, gravity_deg = 0.0;
  double bg = 0.0;  ///< rad/s
  double ba = 0.0;  ///< m/s^2
};

// Huang et al.'s targets (medians): rotation 0.15 deg, td 1 ms, scale 1 %, gravity 0.5 deg, and
// translation 2 cm. Single runs are held to the same except the translation, 3 cm: the lever arm is
// observed only through angular accelerations, and in the 25-seed rendered protocol
// (tools/init_bench/huang_protocol.sh) a quarter of the runs exceed 2.3 cm with a median of 1.2 cm.
// The issue sets no bias targets; the limits are about twice the worst of those 125 runs
// (0.9 mrad/s and 0.035 m/s^2).
void ExpectWithinTargets(const HandOffErrors& e) {
  EXPECT_LT(e.rot_deg, 0.15);
  EXPECT_LT(e.td_ms, 1.0);
  EXPECT_LT(e.trans_m, 0.03);
  EXPECT_LT(e.scale_pct, 1.0);
  EXPECT_LT(e.gravity_deg, 0.5);
  EXPECT_LT(e.bg, 2e-3);
  EXPECT_LT(e.ba, 0.07);
}

HandOffErrors Errors(const sim::SimulatedSequence& seq, const InitResult& r, const char* label) {
  const InitEstimate& e = *r.estimate;
  const CameraCalibration& cam = seq.truth.cameras[0];
  HandOffErrors out;
  out.rot_deg = RotationErrorDeg(e.T_b_c.q(), cam.T_b_c.q());
  out.td_ms = std::abs(e.td - cam.td) * 1e3;
  out.trans_m = (e.T_b_c.p() - cam.T_b_c.p()).norm();
  // Scale: metric keyframe distances against the truth.
  const KeyframeState& first = e.keyframes.front();
  const KeyframeState& last = e.keyframes.back();
  const Eigen::Vector3d p0 = seq.trajectory->Evaluate(first.t_cam + cam.td).T_w_b.p();
  const Eigen::Vector3d p1 = seq.trajectory->Evaluate(last.t_cam + cam.td).T_w_b.p();
  out.scale_pct = std::abs((last.T_w_b.p() - first.T_w_b.p()).norm() / (p1 - p0).norm() - 1.0) * 100.0;
  // Gravity: the estimated world z against the true one, seen from the first body frame.
  const Pose T_w_b0_true = seq.trajectory->Evaluate(first.t_cam + cam.td).T_w_b;
  out.gravity_deg = AngleDeg(first.T_w_b.q().conjugate() * Eigen::Vector3d::UnitZ(),
                             T_w_b0_true.q().conjugate() * Eigen::Vector3d::UnitZ());
  // Against the initial biases: their random walk moves them by ~1e-4 rad/s and ~0.01 m/s^2 here.
  out.bg = (e.bg - seq.bg0).norm();
  out.ba = (e.ba - seq.ba0).norm();
  std::printf(
      "%s td %+.3f: %.2f s data, %d kf, %.1f ms (sfm %.1f, gyro %.1f, joint %.1f, lin %.1f, ref %.1f): "
      "rot %.3f deg, td %.3f ms, p %.4f m, scale %.2f %%, g %.3f deg, bg %.4f, ba %.4f\n",
      label, cam.td, r.data_time_s, r.num_keyframes, r.last_attempt_times.total_ms, r.last_attempt_times.sfm_ms,
      r.last_attempt_times.gyro_ms, r.last_attempt_times.joint_ms, r.last_attempt_times.linear_ms,
      r.last_attempt_times.refine_ms, out.rot_deg, out.td_ms, out.trans_m, out.scale_pct, out.gravity_deg, out.bg,
      out.ba);
  return out;
}

// Ideal feature positions: checks the chaining of the stages (keyframes, SfM gauge, compensation,
// world alignment) without the SfM's noise sensitivity (see the noisy tests below).
TEST_P(HuangProtocol, InitializesWithCalibrationFromIdealTracks) {
  const PipelineCase c = GetParam();
  const sim::SimulatedSequence seq = test::HuangSequence(c.td, c.seed);
  const RunOutcome run = RunInitializer(seq, 1.0, TestOptions(), false);
  const InitResult& r = run.result;
  ASSERT_EQ(r.status, InitStatus::kSucceeded) << ToString(r.reason) << ": " << r.message;
  ExpectWithinTargets(Errors(seq, r, "ideal"));
  EXPECT_LT(r.data_time_s, 15.0);
}

// Tracks as the frontend delivers them on rendered images (150 per frame, 0.3 px): the joint
// visual-gyroscope adjustment must bring the calibration within Huang et al.'s targets.
class HuangProtocolRealistic : public ::testing::TestWithParam<PipelineCase> {};

TEST_P(HuangProtocolRealistic, InitializesWithCalibrationFromRealisticTracks) {
  const PipelineCase c = GetParam();
  const sim::SimulatedSequence seq = test::RealisticTrackSequence(c.td, c.seed);
  const RunOutcome run = RunInitializer(seq, 1.0, TestOptions(), true);
  const InitResult& r = run.result;
  ASSERT_EQ(r.status, InitStatus::kSucceeded) << ToString(r.reason) << ": " << r.message;
  ExpectWithinTargets(Errors(seq, r, "realistic"));
  EXPECT_LT(r.data_time_s, 10.0);
}

// With 1 px feature noise on the planar floor the five-point/PnP chain can fall into the planar
// (flipped) ambiguity; whatever happens, the initializer must not hand over a wrong answer.
TEST(HuangProtocolNoisy, NeverHandsOverAWrongAnswer) {
  const sim::SimulatedSequence seq = test::HuangSequence(0.05, 21);
  InitializerOptions options = TestOptions();
  options.convergence.max_data_time_s = 4.0;
  const RunOutcome run = RunInitializer(seq, 1.0, options, true);
  const InitResult& r = run.result;
  std::printf("noisy: %s / %s: %s\n", ToString(r.status).c_str(), ToString(r.reason).c_str(), r.message.c_str());
  if (r.status == InitStatus::kSucceeded) {
    const CameraCalibration& cam = seq.truth.cameras[0];
    EXPECT_LT(RotationErrorDeg(r.estimate->T_b_c.q(), cam.T_b_c.q()), 2.0);
    EXPECT_LT(std::abs(r.estimate->td - cam.td), 5e-3);
    EXPECT_LT((r.estimate->T_b_c.p() - cam.T_b_c.p()).norm(), 0.05);
  } else {
    EXPECT_NE(r.reason, InitFailure::kNone);
  }
}

double GravitySigmaDeg(const InitEstimate& e) { return LargestSigma(e.gravity_covariance) * 180.0 / M_PI; }

TEST(GravityGate, HandsOverOnlyOnceTheTiltIsCertainEnough) {
  const sim::SimulatedSequence seq = test::HuangSequence(0.05, 12);
  const RunOutcome ungated = RunInitializer(seq, 0.0, TestOptions(), false);
  ASSERT_EQ(ungated.result.status, InitStatus::kSucceeded) << ungated.result.message;
  const double sigma_deg = GravitySigmaDeg(*ungated.result.estimate);
  ASSERT_GT(sigma_deg, 0.0);

  // A gate every attempt passes changes nothing.
  InitializerOptions gated = TestOptions();
  gated.inertial.max_gravity_sigma_deg = 100.0;
  const RunOutcome passed = RunInitializer(seq, 0.0, gated, false);
  ASSERT_EQ(passed.result.status, InitStatus::kSucceeded) << passed.result.message;
  EXPECT_EQ(passed.result.data_time_s, ungated.result.data_time_s);
  EXPECT_EQ(passed.result.estimate->T_b_c.p(), ungated.result.estimate->T_b_c.p());

  // Below the ungated hand-over's sigma, that hand-over cannot happen: a later one within the gate,
  // or none (the sigma levels off once the window holds its most keyframes).
  gated.inertial.max_gravity_sigma_deg = 0.5 * sigma_deg;
  const RunOutcome waited = RunInitializer(seq, 0.0, gated, false);
  if (waited.result.status == InitStatus::kSucceeded) {
    EXPECT_GT(waited.result.data_time_s, ungated.result.data_time_s);
    EXPECT_LE(GravitySigmaDeg(*waited.result.estimate), gated.inertial.max_gravity_sigma_deg);
  } else {
    EXPECT_NE(waited.result.message.find("gravity_not_converged"), std::string::npos) << waited.result.message;
  }

  // A gate no data meets: every attempt fails on it until the timeout, which says so.
  gated.inertial.max_gravity_sigma_deg = 1e-6;
  gated.convergence.max_data_time_s = 6.0;
  const RunOutcome never = RunInitializer(seq, 0.0, gated, false);
  EXPECT_EQ(never.result.status, InitStatus::kFailed);
  EXPECT_EQ(never.result.reason, InitFailure::kTimedOut);
  EXPECT_NE(never.result.message.find("gravity_not_converged"), std::string::npos) << never.result.message;
}

// Attempts far above a sigma gate are followed by keyframes without an attempt; those attempts
// would have failed anyway, so the hand-over is the one of attempting at every keyframe.
TEST(AttemptBackOff, SkipsHopelessAttemptsAndHandsOverTheSame) {
  const sim::SimulatedSequence seq = test::HuangSequence(0.05, 12);
  InitializerOptions every_keyframe = TestOptions();
  every_keyframe.convergence.skipped_keyframes_per_sigma_doubling = 0.0;
  const InitResult every = RunInitializer(seq, 0.0, every_keyframe, false).result;
  const InitResult backed_off = RunInitializer(seq, 0.0, TestOptions(), false).result;
  std::printf("attempts: %d at every keyframe, %d with the back-off\n", every.attempts, backed_off.attempts);
  ASSERT_EQ(every.status, InitStatus::kSucceeded) << every.message;
  ASSERT_EQ(backed_off.status, InitStatus::kSucceeded) << backed_off.message;
  EXPECT_LT(backed_off.attempts, every.attempts);
  EXPECT_LT(backed_off.total_compute_ms, every.total_compute_ms);
  EXPECT_EQ(backed_off.data_time_s, every.data_time_s);
  EXPECT_EQ(backed_off.estimate->T_b_c.p(), every.estimate->T_b_c.p());
  EXPECT_EQ(backed_off.estimate->td, every.estimate->td);
}

std::string PipelineCaseName(const ::testing::TestParamInfo<PipelineCase>& param_info) {
  return test::TdSeedName(param_info.param.td, param_info.param.seed);
}

INSTANTIATE_TEST_SUITE_P(Sim, HuangProtocol, ::testing::Values(PipelineCase{0.05, 12}, PipelineCase{-0.1, 13}),
                         PipelineCaseName);
INSTANTIATE_TEST_SUITE_P(Sim, HuangProtocolRealistic, ::testing::Values(PipelineCase{0.05, 12}, PipelineCase{-0.1, 13}),
                         PipelineCaseName);

}  // namespace
}  // namespace vio
