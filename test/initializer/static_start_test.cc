// Static start on the real EuRoC slice (V1_01, platform still over the 4.7 s of images): the
// initializer must wait for motion, and its static gyro bias and gravity direction are compared
// with the vicon2gt groundtruth. Then a simulated platform that stands on its pad and takes off
// into Huang et al.'s circle: static while it stands, initialized once it flies.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "sim_fixture.h"
#include "test_util.h"
#include "vio/core/imu_buffer.h"
#include "vio/frontend/feature_tracker.h"
#include "vio/initializer/initializer.h"
#include "vio/io/euroc.h"
#include "vio/sim/simulator.h"
#include "vio/sim/tracked_frames.h"
#include "vio/sim/trajectory.h"

namespace vio {
namespace {

TEST(StaticStart, EurocMicroReportsStaticAndPriors) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  StatusOr<io::EurocDataset> dataset = io::EurocDataset::Open(test::SharedDataDir() + "/euroc_micro");
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  const CameraCalibration& cam = dataset->calibration().cameras[0];
  std::unique_ptr<CameraModel> camera = std::move(cam.MakeModel()).value();
  StatusOr<FeatureTracker> tracker = FeatureTracker::Create(FrontendOptions(), *camera);
  ASSERT_TRUE(tracker.ok()) << tracker.status().message();
  InitializerSensors sensors;
  sensors.cameras = {cam};
  sensors.cameras[0].T_b_c = Pose();  // no prior: identity extrinsic guess, td guess 0
  sensors.cameras[0].td = 0.0;
  sensors.imu_noise = dataset->calibration().imu.noise;
  StatusOr<Initializer> init = Initializer::Create(InitializerOptions(), sensors);
  ASSERT_TRUE(init.ok()) << init.status().message();

  const std::vector<io::ImuRecord>& imu = dataset->imu();
  const std::vector<io::ImageRecord>& images = dataset->images(0);
  size_t next_imu = 0;
  ImuBuffer buffer;
  bool static_seen = false;
  for (const io::ImageRecord& image : images) {
    while (next_imu < imu.size() && imu[next_imu].t_ns <= image.t_ns) {
      ImuSample s;
      s.t = NsToSeconds(imu[next_imu].t_ns);
      s.gyro = imu[next_imu].gyro;
      s.accel = imu[next_imu].accel;
      ASSERT_TRUE(buffer.Add(s).ok());
      ++next_imu;
    }
    const cv::Mat gray = cv::imread(image.path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << image.path;
    StatusOr<TrackedFrame> frame = tracker->Process(NsToSeconds(image.t_ns), gray);
    ASSERT_TRUE(frame.ok()) << frame.status().message();
    ASSERT_TRUE(init->AddFrame(*frame, buffer).ok());
    static_seen = static_seen || init->result().status == InitStatus::kStaticWaitingForMotion;
  }
  const InitResult& r = init->result();
  EXPECT_TRUE(static_seen);
  EXPECT_EQ(r.status, InitStatus::kStaticWaitingForMotion) << r.message;
  EXPECT_EQ(r.message, "static: waiting for motion");
  ASSERT_TRUE(r.static_prior.has_value());
  const StaticPrior& prior = *r.static_prior;

  // Groundtruth over the averaged period.
  Eigen::Vector3d bg_true = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity_b_true = Eigen::Vector3d::Zero();
  int n = 0;
  for (const io::GroundTruthRecord& g : dataset->groundtruth()) {
    const double t = NsToSeconds(g.t_ns);
    if (t < prior.t_end - prior.duration_s || t > prior.t_end) continue;
    bg_true += g.bg;
    gravity_b_true += g.q_w_b.conjugate() * Eigen::Vector3d(0.0, 0.0, -1.0);
    ++n;
  }
  ASSERT_GT(n, 10);
  bg_true /= n;
  gravity_b_true.normalize();
  const double bg_err = (prior.bg - bg_true).norm();
  const double g_err_deg = std::atan2(prior.gravity_direction_b.cross(gravity_b_true).norm(),
                                      prior.gravity_direction_b.dot(gravity_b_true)) *
                           180.0 / M_PI;
  std::printf("static %.2f s (%d samples): bg err %.5f rad/s (|bg| %.4f), gravity err %.3f deg\n", prior.duration_s,
              prior.num_samples, bg_err, bg_true.norm(), g_err_deg);
  // The platform is not perfectly still (2.2 deg/s peaks, 17 mm of path), so the mean gyro carries
  // the residual motion as well as the bias, and vicon2gt's bias is itself an estimate:
  // 0.3 deg/s (5e-3 rad/s) is 7 % of |bg| here. Gravity: an accelerometer bias of 0.1-0.2 m/s^2
  // tilts the mean specific force by 0.6-1.2 deg, so 1.5 deg.
  EXPECT_LT(bg_err, 5e-3);
  EXPECT_LT(g_err_deg, 1.5);
  EXPECT_GT(prior.duration_s, 3.0);
}

// Huang et al.'s circle entered from standstill: the platform stands at the circle's first pose
// for still_s, then the circle's clock ramps up smoothly (its rate follows 3u^2 - 2u^3 over ramp_s,
// so velocity and acceleration stay continuous) and runs at full speed after.
class PadThenCircle final : public sim::Trajectory {
 public:
  PadThenCircle(std::unique_ptr<sim::Trajectory> circle, double still_s, double ramp_s, double flight_s)
      : Trajectory(0.0, still_s + ramp_s + flight_s), circle_(std::move(circle)), still_s_(still_s), ramp_s_(ramp_s) {}

  sim::TrajectoryState Evaluate(double t_in) const override {
    const double t = std::clamp(t_in, t_begin(), t_end());
    double tau = 0.0, rate = 0.0, rate_dot = 0.0;  // circle time, its first and second derivatives
    if (t >= still_s_ + ramp_s_) {
      tau = 0.5 * ramp_s_ + (t - still_s_ - ramp_s_);
      rate = 1.0;
    } else if (t > still_s_) {
      const double u = (t - still_s_) / ramp_s_;
      tau = ramp_s_ * (u * u * u - 0.5 * u * u * u * u);
      rate = 3.0 * u * u - 2.0 * u * u * u;
      rate_dot = (6.0 * u - 6.0 * u * u) / ramp_s_;
    }
    const sim::TrajectoryState c = circle_->Evaluate(tau);
    sim::TrajectoryState s;
    s.T_w_b = c.T_w_b;
    s.v_w_b = rate * c.v_w_b;
    s.a_w_b = rate * rate * c.a_w_b + rate_dot * c.v_w_b;
    s.omega_b = rate * c.omega_b;
    return s;
  }

 private:
  std::unique_ptr<sim::Trajectory> circle_;
  double still_s_, ramp_s_;
};

TEST(StaticStart, PadThenFlightUsesTheStaticPeriodAndInitializes) {
  constexpr double kStillS = 3.0, kRampS = 1.0, kFlightS = 9.0;
  StatusOr<std::unique_ptr<sim::Trajectory>> circle = sim::MakeCircleTrajectory(sim::CircleTrajectoryOptions());
  ASSERT_TRUE(circle.ok()) << circle.status().message();
  // Tracker-like features (as in HuangProtocolRealistic) and td = 50 ms.
  sim::Scenario scenario = sim::HuangCircleScenario(0.05, 41);
  scenario.features.max_per_frame = 150;
  scenario.features.pixel_noise_sigma = 0.3;
  StatusOr<sim::SimulatedSequence> simulated = sim::SimulateFeatures(
      scenario, std::make_shared<const PadThenCircle>(std::move(circle).value(), kStillS, kRampS, kFlightS));
  ASSERT_TRUE(simulated.ok()) << simulated.status().message();
  const sim::SimulatedSequence& seq = *simulated;
  const CameraCalibration& cam = seq.truth.cameras[0];
  std::unique_ptr<CameraModel> camera = std::move(cam.MakeModel()).value();
  const InitializerSensors sensors = test::SimSensors(seq);
  InitializerOptions options;
  // Less than the data it takes (it succeeds after 8.4 s, 5.4 s after the pad): the pad does not
  // count against the timeout, which runs from the last static frame.
  options.convergence.max_data_time_s = 6.0;
  StatusOr<Initializer> init = Initializer::Create(options, sensors);
  ASSERT_TRUE(init.ok()) << init.status().message();

  const std::vector<ImuSample> imu = seq.ImuSamples();
  size_t next_imu = 0;
  ImuBuffer buffer;
  int standing_frames = 0, standing_static = 0, flying_static = 0;
  const double t_first = seq.ToSeconds(seq.CameraFrames(0).front()->t_ns);
  for (const sim::FeatureFrame* frame : seq.CameraFrames(0)) {
    const double t = seq.ToSeconds(frame->t_ns);
    for (; next_imu < imu.size() && imu[next_imu].t <= t; ++next_imu) ASSERT_TRUE(buffer.Add(imu[next_imu]).ok());
    ASSERT_TRUE(init->AddFrame(sim::ToTrackedFrame(seq, *frame, *camera, sim::PixelSource::kNoisy), buffer).ok());
    const bool is_static = init->result().status == InitStatus::kStaticWaitingForMotion;
    // Standing: once a whole stillness window lies behind; flying: once the circle runs at speed.
    const double t_imu = t + cam.td;
    if (t > t_first + options.static_start.window_s && t_imu < kStillS) {
      ++standing_frames;
      standing_static += is_static ? 1 : 0;
    }
    if (t_imu > kStillS + kRampS) flying_static += is_static ? 1 : 0;
    if (init->done()) break;
  }
  const InitResult& r = init->result();
  std::printf("pad then flight: static after %d of %d standing frames, %d flying; %s / %s after %.2f s: %s\n",
              standing_static, standing_frames, flying_static, ToString(r.status).c_str(), ToString(r.reason).c_str(),
              r.data_time_s, r.message.c_str());
  EXPECT_EQ(standing_static, standing_frames);
  EXPECT_EQ(flying_static, 0);
  ASSERT_TRUE(r.static_prior.has_value());
  const StaticPrior& prior = *r.static_prior;
  // The static period ends as the platform starts to move (the ramp is slow at first).
  EXPECT_GT(prior.t_end, kStillS - 0.2);
  EXPECT_LT(prior.t_end, kStillS + 0.5 * kRampS);
  // Gyro noise over ~2 s averages to ~1e-4 rad/s; the bias random walk moves it less.
  EXPECT_LT((prior.bg - seq.bg0).norm(), 1e-3);
  // The accelerometer bias (0.12 m/s^2 across gravity here) tilts the static gravity by ~0.7 deg.
  const Eigen::Vector3d gravity_b_true = seq.trajectory->T_w_b(0.0).q().conjugate() * Eigen::Vector3d(0.0, 0.0, -1.0);
  EXPECT_LT(test::AngleDeg(prior.gravity_direction_b, gravity_b_true), 1.0);

  ASSERT_EQ(r.status, InitStatus::kSucceeded) << ToString(r.reason) << ": " << r.message;
  const InitEstimate& e = *r.estimate;
  const double rot_deg = test::RotationErrorDeg(e.T_b_c.q(), cam.T_b_c.q());
  const double td_ms = std::abs(e.td - cam.td) * 1e3;
  const double trans_m = (e.T_b_c.p() - cam.T_b_c.p()).norm();
  const double bg_err = (e.bg - seq.bg0).norm();
  std::printf("pad then flight: rot %.3f deg, td %.3f ms, p %.4f m, bg %.5f rad/s\n", rot_deg, td_ms, trans_m, bg_err);
  // One run whose window begins in the slow part of the ramp: about twice Huang's median targets
  // (seeds 41-44 gave at most 0.17 deg, 1.1 ms and 3.7 cm; this is seed 41), and the benchmark's
  // success limit for the translation.
  EXPECT_LT(rot_deg, 0.3);
  EXPECT_LT(td_ms, 2.0);
  EXPECT_LT(trans_m, 0.05);
  EXPECT_LT(bg_err, 2e-3);
  const Pose T_w_b0 = seq.trajectory->T_w_b(e.keyframes.front().t_cam + cam.td);
  EXPECT_LT(test::AngleDeg(e.keyframes.front().T_w_b.q().conjugate() * Eigen::Vector3d::UnitZ(),
                           T_w_b0.q().conjugate() * Eigen::Vector3d::UnitZ()),
            0.5);
}

}  // namespace
}  // namespace vio
