// The whole initializer on degenerate motions (issue 5): each run must end in a named failure or a
// wait, never in a confident wrong answer. Feature-level simulation with Huang et al.'s camera, IMU
// noise, biases, extrinsic and td = 50 ms; default options (no extrinsic or time-offset prior)
// except a 10 s data cap. Only the initializer's public API is used.
//
// The reasons asserted were the same for three seed sets (here, +100, +200): not_enough_rotation
// (excitation 0.02-0.04 < 0.1) without rotation or about one axis; scale_not_positive (|scale| <
// 3e-3) when the camera rotates without the body accelerating; a static start when hovering (under
// 1 px feature noise as well as tracker-like noise), and never one for slow constant-rate motion.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/imu_buffer.h"
#include "vio/core/so3.h"
#include "vio/initializer/initializer.h"
#include "vio/sim/simulator.h"
#include "vio/sim/tracked_frames.h"
#include "vio/sim/trajectory.h"

#include "sim_fixture.h"

namespace vio {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kTrueTd = 0.05;       // s
constexpr double kMaxDataTime = 10.0;  // s

// Success limits of issue 5 (benchmark defaults): a hand-over beyond any of them is wrong.
constexpr double kMaxScaleErrPct = 5.0;
constexpr double kMaxGravityErrDeg = 2.0;
constexpr double kMaxRotErrDeg = 2.0;
constexpr double kMaxTransErrM = 0.05;
constexpr double kMaxTdErrMs = 5.0;

/// a sin(2 pi t / period + phase) per axis; zero amplitude gives zero.
struct Sinusoids {
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();
  Eigen::Vector3d period_s = Eigen::Vector3d::Ones();
  Eigen::Vector3d phase_rad = Eigen::Vector3d::Zero();

  void Evaluate(double t, Eigen::Vector3d* value, Eigen::Vector3d* rate, Eigen::Vector3d* accel) const {
    for (int i = 0; i < 3; ++i) {
      const double w = kTwoPi / period_s[i];
      const double s = std::sin(w * t + phase_rad[i]), c = std::cos(w * t + phase_rad[i]);
      (*value)[i] = amplitude[i] * s;
      (*rate)[i] = amplitude[i] * w * c;
      (*accel)[i] = -amplitude[i] * w * w * s;
    }
  }
};

/// Body motion made of a constant velocity plus sinusoids in position, and Z-Y-X Euler angles
/// (roll, pitch, yaw) made of constant rates plus sinusoids: every degenerate motion of the issue.
struct MotionSpec {
  Eigen::Vector3d start_w = Eigen::Vector3d(0.0, 0.0, 1.5);  ///< m
  Eigen::Vector3d velocity_w = Eigen::Vector3d::Zero();      ///< m/s
  Sinusoids position;                                        ///< m
  Eigen::Vector3d angle_rate = Eigen::Vector3d::Zero();      ///< rad/s (roll, pitch, yaw)
  Sinusoids angles;                                          ///< rad (roll, pitch, yaw)
  double duration_s = 11.0;
};

class SpecTrajectory final : public sim::Trajectory {
 public:
  explicit SpecTrajectory(const MotionSpec& spec) : Trajectory(0.0, spec.duration_s), spec_(spec) {}

  sim::TrajectoryState Evaluate(double t_in) const override {
    const double t = std::clamp(t_in, t_begin(), t_end());
    sim::TrajectoryState s;
    Eigen::Vector3d p;
    spec_.position.Evaluate(t, &p, &s.v_w_b, &s.a_w_b);
    p += spec_.start_w + spec_.velocity_w * t;
    s.v_w_b += spec_.velocity_w;
    Eigen::Vector3d angle, rate, unused;
    spec_.angles.Evaluate(t, &angle, &rate, &unused);
    angle += spec_.angle_rate * t;
    rate += spec_.angle_rate;
    // R_w_b = Rz(yaw) Ry(pitch) Rx(roll); body rate from the Euler rates.
    const Eigen::Matrix3d Rx = Eigen::AngleAxisd(angle.x(), Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(angle.y(), Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(angle.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.omega_b =
        Rx.transpose() * (Ry.transpose() * Eigen::Vector3d(0.0, 0.0, rate.z()) + Eigen::Vector3d(0.0, rate.y(), 0.0)) +
        Eigen::Vector3d(rate.x(), 0.0, 0.0);
    s.T_w_b = Pose(Eigen::Matrix3d(Rz * Ry * Rx), p);
    return s;
  }

 private:
  MotionSpec spec_;
};

sim::SimulatedSequence Simulate(std::shared_ptr<const sim::Trajectory> trajectory, uint64_t seed,
                                double pixel_noise_sigma = 1.0) {
  sim::Scenario scenario = sim::HuangCircleScenario(kTrueTd, seed);
  scenario.features.pixel_noise_sigma = pixel_noise_sigma;
  StatusOr<sim::SimulatedSequence> seq = sim::SimulateFeatures(scenario, std::move(trajectory));
  CHECK(seq.ok()) << seq.status().message();
  return std::move(seq).value();
}

sim::SimulatedSequence SimulateSpec(const MotionSpec& spec, uint64_t seed, double pixel_noise_sigma = 1.0) {
  return Simulate(std::make_shared<const SpecTrajectory>(spec), seed, pixel_noise_sigma);
}

struct RunOutcome {
  InitResult result;
  /// Attempts that ended with each reason (a frame without an attempt keeps the last one's reason).
  std::map<InitFailure, int> reason_counts;
  int frames = 0;
  int static_frames = 0;  ///< Frames after which the status was kStaticWaitingForMotion.
};

// Feeds camera 0 and the IMU in time order, as a driver would, until done or the end of the data.
RunOutcome RunInitializer(const sim::SimulatedSequence& seq) {
  const CameraCalibration& cam = seq.truth.cameras[0];
  std::unique_ptr<CameraModel> camera = std::move(cam.MakeModel()).value();
  const InitializerSensors sensors = test::SimSensors(seq);
  InitializerOptions options;
  options.convergence.max_data_time_s = kMaxDataTime;
  StatusOr<Initializer> init = Initializer::Create(options, sensors);
  CHECK(init.ok()) << init.status().message();
  const std::vector<ImuSample> imu = seq.ImuSamples();
  size_t next_imu = 0;
  ImuBuffer buffer;
  RunOutcome run;
  int attempts_seen = 0;
  for (const sim::FeatureFrame* frame : seq.CameraFrames(0)) {
    const double t = seq.ToSeconds(frame->t_ns);
    for (; next_imu < imu.size() && imu[next_imu].t <= t; ++next_imu) {
      EXPECT_TRUE(buffer.Add(imu[next_imu]).ok());
    }
    EXPECT_TRUE(init->AddFrame(sim::ToTrackedFrame(seq, *frame, *camera, sim::PixelSource::kNoisy), buffer).ok());
    const InitResult& r = init->result();
    if (r.attempts > attempts_seen) ++run.reason_counts[r.reason];
    attempts_seen = r.attempts;
    ++run.frames;
    if (r.status == InitStatus::kStaticWaitingForMotion) ++run.static_frames;
    if (init->done()) break;
  }
  run.result = init->result();
  return run;
}

// The failure most attempts ended with, besides the final time-out: what kept the initializer from
// handing over.
InitFailure DominantReason(const RunOutcome& run) {
  InitFailure dominant = InitFailure::kNone;
  int most = 0;
  for (const auto& [reason, count] : run.reason_counts) {
    const bool waiting = reason == InitFailure::kNone || reason == InitFailure::kTooFewKeyframes;
    if (!waiting && reason != InitFailure::kTimedOut && count > most) {
      dominant = reason;
      most = count;
    }
  }
  return dominant;
}

struct HandOverErrors {
  double rot_deg = 0.0, trans_m = 0.0, td_ms = 0.0, scale_pct = 0.0, gravity_deg = 0.0;
};

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// The benchmark's error definitions: scale from the metric distance between the first and last
// keyframes, gravity as the world z seen from the first body frame.
HandOverErrors ErrorsOf(const sim::SimulatedSequence& seq, const InitEstimate& e) {
  const CameraCalibration& cam = seq.truth.cameras[0];
  HandOverErrors err;
  err.rot_deg = so3::AngularDistance(e.T_b_c.q(), cam.T_b_c.q()) * 180.0 / M_PI;
  err.trans_m = (e.T_b_c.p() - cam.T_b_c.p()).norm();
  err.td_ms = std::abs(e.td - cam.td) * 1e3;
  const KeyframeState& first = e.keyframes.front();
  const KeyframeState& last = e.keyframes.back();
  const Pose T_w_b0 = seq.trajectory->T_w_b(first.t_cam + cam.td);
  const Pose T_w_b1 = seq.trajectory->T_w_b(last.t_cam + cam.td);
  const double true_distance = (T_w_b1.p() - T_w_b0.p()).norm();
  const double distance = (last.T_w_b.p() - first.T_w_b.p()).norm();
  // A motion that returns to its start has no distance to compare: any scale is then wrong.
  err.scale_pct = true_distance > 1e-3 ? std::abs(distance / true_distance - 1.0) * 100.0 : 1e9;
  err.gravity_deg = AngleDeg(first.T_w_b.q().conjugate() * Eigen::Vector3d::UnitZ(),
                             T_w_b0.q().conjugate() * Eigen::Vector3d::UnitZ());
  return err;
}

std::string Describe(const RunOutcome& run) {
  const InitResult& r = run.result;
  std::string s = ToString(r.status) + " / " + ToString(r.reason) + " (mostly " + ToString(DominantReason(run)) +
                  ") after " + std::to_string(r.data_time_s) + " s, " + std::to_string(r.num_keyframes) + " kf, " +
                  std::to_string(r.attempts) + " attempts, " + std::to_string(r.total_compute_ms) +
                  " ms: " + r.message + "; reasons seen:";
  for (const auto& [reason, count] : run.reason_counts) s += " " + ToString(reason) + " x" + std::to_string(count);
  return s;
}

// The invariant of every case: a success is within the limits; anything else is a wait or
// a failure with a reason. Returns whether the run handed over (accurately).
bool CheckNoConfidentWrongAnswer(const char* name, const sim::SimulatedSequence& seq, const RunOutcome& run) {
  const InitResult& r = run.result;
  std::printf("%s: %s\n", name, Describe(run).c_str());
  if (r.status == InitStatus::kSucceeded) {
    EXPECT_TRUE(r.estimate.has_value());
    if (!r.estimate.has_value()) return false;
    const HandOverErrors e = ErrorsOf(seq, *r.estimate);
    std::printf("%s: handed over with rot %.3f deg, trans %.4f m, td %.3f ms, scale %.2f %%, gravity %.3f deg\n", name,
                e.rot_deg, e.trans_m, e.td_ms, e.scale_pct, e.gravity_deg);
    EXPECT_LT(e.rot_deg, kMaxRotErrDeg) << name;
    EXPECT_LT(e.trans_m, kMaxTransErrM) << name;
    EXPECT_LT(e.td_ms, kMaxTdErrMs) << name;
    EXPECT_LT(e.scale_pct, kMaxScaleErrPct) << name;
    EXPECT_LT(e.gravity_deg, kMaxGravityErrDeg) << name;
    return true;
  }
  if (r.status == InitStatus::kFailed) {
    EXPECT_NE(r.reason, InitFailure::kNone) << name;
  }
  return false;
}

// A degenerate motion must not hand over at all.
void ExpectFailureOrWait(const char* name, const sim::SimulatedSequence& seq, const RunOutcome& run) {
  const bool handed_over = CheckNoConfidentWrongAnswer(name, seq, run);
  EXPECT_FALSE(handed_over) << name << ": " << Describe(run);
}

// Constant orientation, accelerating in all three axes (up to ~0.7 m/s^2): the gyroscope sees only
// its bias, the extrinsic rotation is unobservable (Yang & Shen V-A.2).
TEST(DegenerateMotion, PureTranslationEndsWithNotEnoughRotation) {
  MotionSpec spec;
  spec.position.amplitude = Eigen::Vector3d(0.4, 0.3, 0.15);
  spec.position.period_s = Eigen::Vector3d(5.0, 4.0, 3.0);
  spec.position.phase_rad = Eigen::Vector3d(0.0, 1.0, 2.0);
  const sim::SimulatedSequence seq = SimulateSpec(spec, 31);
  const RunOutcome run = RunInitializer(seq);
  ExpectFailureOrWait("pure translation", seq, run);
  EXPECT_EQ(run.result.status, InitStatus::kFailed);
  EXPECT_EQ(run.result.reason, InitFailure::kTimedOut);
  EXPECT_EQ(DominantReason(run), InitFailure::kNotEnoughRotation) << Describe(run);
}

// Straight line at constant velocity, no rotation: neither rotation nor scale is observable.
TEST(DegenerateMotion, ConstantVelocityEndsWithNotEnoughRotation) {
  MotionSpec spec;
  spec.velocity_w = Eigen::Vector3d(0.25, 0.1, 0.02);
  const sim::SimulatedSequence seq = SimulateSpec(spec, 32);
  const RunOutcome run = RunInitializer(seq);
  ExpectFailureOrWait("constant velocity", seq, run);
  EXPECT_EQ(run.result.status, InitStatus::kFailed);
  EXPECT_EQ(run.result.reason, InitFailure::kTimedOut);
  EXPECT_EQ(DominantReason(run), InitFailure::kNotEnoughRotation) << Describe(run);
}

// The body moves at constant velocity while rotating about all axes: the rotation calibrates, but
// only the 10 cm lever arm accelerates the camera (~0.01 m/s^2, far below the unknown accelerometer
// bias), so the scale is unobservable.
TEST(DegenerateMotion, ConstantVelocityWithRotationEndsWithScaleNotPositive) {
  MotionSpec spec;
  spec.velocity_w = Eigen::Vector3d(0.25, 0.1, 0.02);
  spec.angles.amplitude = Eigen::Vector3d(0.15, 0.12, 0.25);
  spec.angles.period_s = Eigen::Vector3d(3.1, 4.3, 6.1);
  spec.angles.phase_rad = Eigen::Vector3d(0.3, 1.1, 0.0);
  const sim::SimulatedSequence seq = SimulateSpec(spec, 33);
  const RunOutcome run = RunInitializer(seq);
  ExpectFailureOrWait("constant velocity with rotation", seq, run);
  EXPECT_EQ(run.result.status, InitStatus::kFailed);
  EXPECT_EQ(DominantReason(run), InitFailure::kScaleNotPositive) << Describe(run);
}

// A fifth of Huang's circle in 12 s (0.3 m/s) without roll and pitch: rotation about the vertical axis
// only leaves the extrinsic rotation about that axis unobservable.
TEST(DegenerateMotion, RotationAboutOneAxisEndsWithNotEnoughRotation) {
  sim::CircleTrajectoryOptions circle;
  circle.laps = 0.2;
  circle.duration_s = 12.0;
  circle.vertical_amplitude_m = 0.5;
  circle.roll_amplitude_rad = 0.0;
  circle.pitch_amplitude_rad = 0.0;
  StatusOr<std::unique_ptr<sim::Trajectory>> trajectory = sim::MakeCircleTrajectory(circle);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status().message();
  const sim::SimulatedSequence seq = Simulate(std::move(trajectory).value(), 34);
  const RunOutcome run = RunInitializer(seq);
  ExpectFailureOrWait("rotation about one axis", seq, run);
  EXPECT_EQ(run.result.status, InitStatus::kFailed);
  EXPECT_EQ(run.result.reason, InitFailure::kTimedOut);
  EXPECT_EQ(DominantReason(run), InitFailure::kNotEnoughRotation) << Describe(run);
}

MotionSpec HoveringSpec() {
  MotionSpec spec;
  spec.position.amplitude = Eigen::Vector3d(0.002, 0.002, 0.001);
  spec.position.period_s = Eigen::Vector3d(0.7, 0.9, 1.1);
  spec.angles.amplitude = Eigen::Vector3d(0.001, 0.001, 0.0015);
  spec.angles.period_s = Eigen::Vector3d(0.8, 1.0, 1.3);
  return spec;
}

// Near-stationary with millimetre and milliradian jitter (accelerations ~0.15 m/s^2; the image
// moves by up to ~1.9 px between frames a second apart, 1 px on average), seen with Huang's 1 px
// feature noise. The mean displacement of the noisy features exceeds the 1.5 px stillness threshold
// by noise alone (~1.8 px), which made this case end in not_enough_parallax; the stillness test now
// fits the motion field and removes the part the noise explains (MeasureImageMotion), so the
// hovering platform counts as still, as it does under tracker-like noise: the jitter itself only
// reaches the threshold on a few frames, which restart the static period. Such a frame is not a
// take-off: the timeout counts from the last static frame (in another noise draw one came at
// 10.0 s, the timeout, and failed the run while the timeout counted from the first frame).
void ExpectHoveringWaitsForMotion(const char* name, double pixel_noise_sigma) {
  const sim::SimulatedSequence seq = SimulateSpec(HoveringSpec(), 35, pixel_noise_sigma);
  const RunOutcome run = RunInitializer(seq);
  ExpectFailureOrWait(name, seq, run);
  std::printf("%s: static after %d of %d frames\n", name, run.static_frames, run.frames);
  EXPECT_EQ(run.result.status, InitStatus::kStaticWaitingForMotion) << Describe(run);
  // Every frame but those of the first (filling) window and a few at the jitter's peaks.
  EXPECT_GT(run.static_frames, 0.8 * run.frames) << Describe(run);
  EXPECT_TRUE(run.result.static_prior.has_value());
}

TEST(DegenerateMotion, HoveringUnderPixelNoiseWaitsForMotion) { ExpectHoveringWaitsForMotion("hovering", 1.0); }

TEST(DegenerateMotion, HoveringWithTrackerNoiseWaitsForMotion) {
  ExpectHoveringWaitsForMotion("hovering, tracker noise", 0.2);
}

// Slow motions at constant rate leave the IMU variance at its noise level, so only the images can
// tell them from stillness: a 1 cm/s drift (~3 px/s on the floor 1.5 m below) and a 0.4 deg/s
// tilt (~3 px/s), each under 1 px feature noise, must never be reported as static.
TEST(DegenerateMotion, SlowConstantRateMotionIsNotStatic) {
  MotionSpec drift;
  drift.velocity_w = Eigen::Vector3d(0.01, 0.0, 0.0);
  MotionSpec tilt;
  tilt.angle_rate = Eigen::Vector3d(0.4 * M_PI / 180.0, 0.0, 0.0);
  for (const auto& [name, spec] : {std::make_pair("slow drift", drift), std::make_pair("slow tilt", tilt)}) {
    const sim::SimulatedSequence seq = SimulateSpec(spec, 37);
    const RunOutcome run = RunInitializer(seq);
    ExpectFailureOrWait(name, seq, run);
    // A static period seen at any time leaves its prior behind.
    EXPECT_FALSE(run.result.static_prior.has_value()) << name << ": " << Describe(run);
  }
}

// Rotation about all axes about a fixed body position: only the 10 cm lever arm translates the
// camera, so the SfM has almost no baseline and scale/translation are unobservable.
TEST(DegenerateMotion, PureRotationEndsWithScaleNotPositive) {
  MotionSpec spec;
  spec.angles.amplitude = Eigen::Vector3d(0.15, 0.12, 0.25);
  spec.angles.period_s = Eigen::Vector3d(3.1, 4.3, 6.1);
  spec.angles.phase_rad = Eigen::Vector3d(0.3, 1.1, 0.0);
  const sim::SimulatedSequence seq = SimulateSpec(spec, 36);
  const RunOutcome run = RunInitializer(seq);
  ExpectFailureOrWait("pure rotation", seq, run);
  EXPECT_EQ(run.result.status, InitStatus::kFailed);
  EXPECT_EQ(DominantReason(run), InitFailure::kScaleNotPositive) << Describe(run);
}

}  // namespace
}  // namespace vio
