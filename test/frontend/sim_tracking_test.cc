// FeatureTracker on rendered simulator images: every track must stay on the scene point it
// started on. A track's scene point is the wall point seen at its first pixel (ray cast); in later
// frames its true pixel is that point's exact projection.
//
// Two figures: the error of each frame-to-frame step and the accumulated error over whole tracks.
// The targets (median < 0.2 px, p95 < 0.5 px) apply to both. Translational KLT alone
// drifts under scale, rotation and perspective change (0.03-0.07 px per frame, whole-track median
// 0.3-0.7 px); the affine refinement against each track's reference patch removes that drift.
// A jump onto another texture corner would show as a step of several pixels in one frame.

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vio/core/stats.h"
#include "vio/frontend/feature_tracker.h"
#include "vio/sim/simulator.h"

namespace vio {
namespace {

struct TrackTruth {
  Eigen::Vector3d p_w;
  Eigen::Vector2d last_error = Eigen::Vector2d::Zero();
};

struct SimResult {
  std::vector<double> step_errors_px;  ///< |change of a track's error vector| over one frame
  std::vector<double> errors_px;       ///< |tracked - true| of every observation after the first
  double features_per_frame_mean = 0.0;
  int frames = 0;
};

SimResult RunSimulation(const sim::Scenario& scenario, bool use_rotation) {
  SimResult result;
  auto sequence = sim::SimulateFeatures(scenario);
  EXPECT_TRUE(sequence.ok()) << sequence.status().message();
  if (!sequence.ok()) return result;
  auto renderer = sim::FrameRenderer::Create(*sequence, scenario.render);
  EXPECT_TRUE(renderer.ok()) << renderer.status().message();
  auto camera = sequence->truth.cameras.at(0).MakeModel();
  EXPECT_TRUE(camera.ok()) << camera.status().message();
  if (!renderer.ok() || !camera.ok()) return result;
  auto tracker = FeatureTracker::Create(FrontendOptions(), **camera);
  EXPECT_TRUE(tracker.ok()) << tracker.status().message();
  if (!tracker.ok()) return result;

  std::map<FeatureId, TrackTruth> truth;
  cv::Mat image;
  const sim::FeatureFrame* previous = nullptr;
  long long features = 0;
  for (const sim::FeatureFrame* frame : sequence->CameraFrames(0)) {
    renderer->Render(*frame, &image);
    std::optional<Eigen::Quaterniond> R_prev_curr;
    if (use_rotation && previous != nullptr) R_prev_curr = (previous->T_w_c.Inverse() * frame->T_w_c).q();
    auto tracked = tracker->Process(sequence->ToSeconds(frame->t_ns), image, R_prev_curr);
    EXPECT_TRUE(tracked.ok()) << tracked.status().message();
    if (!tracked.ok()) return result;
    ++result.frames;
    features += static_cast<long long>(tracked->features.size());
    for (const FeatureObservation& f : tracked->features) {
      if (f.track_length == 1) {
        Eigen::Vector3d p_w;
        if (sim::BackProjectFromFrame(*sequence, *frame, f.pixel, &p_w)) truth[f.id] = {p_w};
        continue;
      }
      const auto it = truth.find(f.id);
      if (it == truth.end()) continue;
      Eigen::Vector2d uv;
      if (!sim::ProjectToFrame(*sequence, *frame, it->second.p_w, &uv)) {
        ADD_FAILURE() << "feature " << f.id << " tracked outside the true image";
        continue;
      }
      const Eigen::Vector2d error = f.pixel - uv;
      result.errors_px.push_back(error.norm());
      result.step_errors_px.push_back((error - it->second.last_error).norm());
      it->second.last_error = error;
    }
    previous = frame;
  }
  if (result.frames > 0) result.features_per_frame_mean = static_cast<double>(features) / result.frames;
  return result;
}

void ExpectAccurate(const SimResult& r) {
  EXPECT_GE(r.frames, 40);
  EXPECT_GT(r.features_per_frame_mean, 140.0);
  ASSERT_GT(r.errors_px.size(), 40u * 100u);
  const double step_median = Percentile(r.step_errors_px, 0.5);
  const double step_p95 = Percentile(r.step_errors_px, 0.95);
  const double step_max = Percentile(r.step_errors_px, 1.0);
  const double median = Percentile(r.errors_px, 0.5);
  const double p95 = Percentile(r.errors_px, 0.95);
  std::printf(
      "sim tracking: %d frames, %.1f features/frame; per-frame step error median %.3f px, p95 %.3f px, "
      "max %.3f px; accumulated error median %.3f px, p95 %.3f px, max %.3f px\n",
      r.frames, r.features_per_frame_mean, step_median, step_p95, step_max, median, p95, Percentile(r.errors_px, 1.0));
  EXPECT_LT(step_median, 0.2);
  EXPECT_LT(step_p95, 0.5);
  EXPECT_LT(step_max, 1.0);  // no jumps
  EXPECT_LT(median, 0.2);
  EXPECT_LT(p95, 0.5);
}

sim::Scenario EurocCamera(sim::Scenario scenario) {
  scenario.cameras = {sim::EurocCam0()};  // 752x480 with radial-tangential distortion
  return scenario;
}

// Huang et al.'s circle: 1.3 m/s, 18 deg/s yaw plus roll and pitch; a 3 s arc.
TEST(SimTracking, FastCircleTracksFollowTheirScenePoints) {
  sim::Scenario scenario = EurocCamera(sim::HuangCircleScenario(0.0, 11));
  scenario.trajectory.circle.duration_s = 3.0;
  scenario.trajectory.circle.laps = 3.0 / 20.0;
  ExpectAccurate(RunSimulation(scenario, /*use_rotation=*/false));
}

// EuRoC V1_01 motion in a Vicon-like room, with image noise and gyro-aided prediction.
TEST(SimTracking, EurocMotionTracksFollowTheirScenePointsWithNoiseAndGyro) {
  const std::string groundtruth = test::SharedDataDir() + "/euroc_groundtruth/V1_01_easy.txt";
  VIO_SKIP_WITHOUT_SHARED_DATA();
  sim::Scenario scenario = sim::EurocRoomScenario(groundtruth, 0.0, 11);
  scenario.trajectory.spline.start_s = 20.0;
  scenario.trajectory.spline.duration_s = 3.0;
  scenario.render.pixel_noise_sigma = 2.0;
  ExpectAccurate(RunSimulation(scenario, /*use_rotation=*/true));
}

}  // namespace
}  // namespace vio
