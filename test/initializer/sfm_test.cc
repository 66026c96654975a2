// Stage 0 alone on feature-level simulated data: accuracy of the up-to-scale camera poses against
// the truth (first keyframe aligned by construction, scale aligned by least squares).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim_fixture.h"
#include "vio/core/imu_buffer.h"
#include "vio/initializer/gyro_alignment.h"
#include "vio/initializer/sfm.h"

namespace vio {
namespace {

using test::RotationErrorDeg;

struct SfmCase {
  double td;
  uint64_t seed;
  bool noisy;
};

std::string SfmCaseName(const SfmCase& c) {
  return std::string(c.noisy ? "noisy_" : "ideal_") + test::TdSeedName(c.td, c.seed);
}

void PrintTo(const SfmCase& c, std::ostream* os) { *os << SfmCaseName(c); }

struct SfmErrors {
  double max_rot_deg = 0.0;
  double max_pos_rel = 0.0;  ///< Position error over the window's path extent.
};

// Every `step`-th frame of camera 0 from `start_s`, with truth T_c0_c.
void MakeWindow(const sim::SimulatedSequence& seq, double start_s, int count, int step, bool noisy,
                std::vector<TrackedFrame>* frames, std::vector<Pose>* truth) {
  const CameraCalibration& cam = seq.truth.cameras[0];
  std::unique_ptr<CameraModel> camera = std::move(cam.MakeModel()).value();
  Pose T_c0_w;
  int index = 0;
  for (const sim::FeatureFrame* f : seq.CameraFrames(0)) {
    if (static_cast<int>(frames->size()) >= count) break;
    if (seq.ToSeconds(f->t_ns) < start_s) continue;
    if (index++ % step != 0) continue;
    if (frames->empty()) T_c0_w = f->T_w_c.Inverse();
    truth->push_back(T_c0_w * f->T_w_c);
    frames->push_back(
        sim::ToTrackedFrame(seq, *f, *camera, noisy ? sim::PixelSource::kNoisy : sim::PixelSource::kIdeal));
  }
}

SfmErrors Compare(const SfmResult& r, const std::vector<Pose>& truth, bool print) {
  // Least-squares scale of the SfM positions onto the true ones (both in c0).
  double num = 0.0, den = 0.0, extent = 0.0;
  for (size_t k = 0; k < truth.size(); ++k) {
    num += r.keyframes[k].T_c0_c.p().dot(truth[k].p());
    den += r.keyframes[k].T_c0_c.p().squaredNorm();
    extent = std::max(extent, truth[k].p().norm());
  }
  const double s = den > 0.0 ? num / den : 0.0;
  SfmErrors e;
  for (size_t k = 0; k < truth.size(); ++k) {
    const double rot = RotationErrorDeg(r.keyframes[k].T_c0_c.q(), truth[k].q());
    const double pos = (s * r.keyframes[k].T_c0_c.p() - truth[k].p()).norm() / extent;
    if (print) std::printf("  kf %2zu: rot %.3f deg, pos %.2f %%\n", k, rot, 100.0 * pos);
    e.max_rot_deg = std::max(e.max_rot_deg, rot);
    e.max_pos_rel = std::max(e.max_pos_rel, pos);
  }
  return e;
}

class SfmOnHuangCircle : public ::testing::TestWithParam<SfmCase> {};

TEST_P(SfmOnHuangCircle, RecoversUpToScalePoses) {
  const SfmCase c = GetParam();
  const sim::SimulatedSequence seq = test::HuangSequence(c.td, c.seed);
  std::vector<TrackedFrame> frames;
  std::vector<Pose> truth;
  MakeWindow(seq, 1.0, 25, 2, c.noisy, &frames, &truth);
  ASSERT_EQ(frames.size(), 25u);
  const auto start = std::chrono::steady_clock::now();
  const SfmResult r = RunSfm(frames, seq.truth.cameras[0].params[0], SfmOptions());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.failure, InitFailure::kNone) << r.message;
  std::printf("sfm: %.1f ms, reference kf %d, parallax %.1f px, rms %.3f px, %d obs\n", ms, r.reference_keyframe,
              r.reference_parallax_px, r.reprojection_rms_px, r.num_observations);
  const SfmErrors e = Compare(r, truth, true);
  std::printf("sfm: max rot %.3f deg, max pos %.2f %% of extent\n", e.max_rot_deg, 100.0 * e.max_pos_rel);
  // With 1 px noise the bundle adjustment converges to the optimum of the tracks it keeps: on the
  // mostly planar floor rotation trades against translation, and with max_tracks_per_keyframe
  // = 100 of the 500 simulated features the rotations drift by 0.5-0.7 deg over 25 keyframes
  // (0.12 deg with all of them, as a bundle adjustment started at the truth). The initializer
  // removes that drift with the gyroscope (RefineWithVisualGyroscope). Before the homography
  // hypotheses and third-view check, two of these three seeds fell into the mirrored planar
  // solution (> 40 deg).
  EXPECT_LT(e.max_rot_deg, c.noisy ? 0.8 : 0.01);
  EXPECT_LT(e.max_pos_rel, c.noisy ? 0.02 : 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Sim, SfmOnHuangCircle,
                         ::testing::Values(SfmCase{0.05, 21, true}, SfmCase{0.0, 12, true}, SfmCase{-0.1, 13, true},
                                           SfmCase{0.05, 12, false}),
                         [](const ::testing::TestParamInfo<SfmCase>& param_info) {
                           return SfmCaseName(param_info.param);
                         });

// The joint visual-gyroscope adjustment on the drifting window above (1 px noise, 100 tracks per
// keyframe): the gyroscope halves the rotation drift, sharpens the positions stage 2 needs and
// pins the time offset. (The extrinsic rotation stays at the ~0.6 deg these tracks allow; with
// frontend-like tracks initializer_test's HuangProtocolRealistic meets 0.15 deg.)
TEST(VisualGyroRefinement, RemovesTheRotationDriftOfTheSfm) {
  const sim::SimulatedSequence seq = test::HuangSequence(0.05, 21);
  std::vector<TrackedFrame> frames;
  std::vector<Pose> truth;
  MakeWindow(seq, 1.0, 25, 2, true, &frames, &truth);
  ASSERT_EQ(frames.size(), 25u);
  const double f = seq.truth.cameras[0].params[0];
  const SfmResult sfm = RunSfm(frames, f, SfmOptions());
  ASSERT_EQ(sfm.failure, InitFailure::kNone) << sfm.message;
  const ImuBuffer imu = ImuBuffer::FromSamples(seq.ImuSamples()).value();
  const GyroAlignmentOptions options;
  const GyroAlignmentGuess guess;
  const GyroAlignmentResult stage1 = AlignGyroscope(sfm.keyframes, imu, seq.truth.imu.noise, options, guess);
  ASSERT_EQ(stage1.failure, InitFailure::kNone) << stage1.message;
  const VisualGyroRefinement joint =
      RefineWithVisualGyroscope(frames, sfm, stage1, imu, seq.truth.imu.noise, f, options, guess);
  ASSERT_TRUE(joint.usable);
  SfmResult refined = sfm;
  refined.keyframes = joint.keyframes;
  const SfmErrors before = Compare(sfm, truth, false);
  const SfmErrors after = Compare(refined, truth, false);
  const CameraCalibration& cam = seq.truth.cameras[0];
  const double rot_before = RotationErrorDeg(stage1.q_b_c, cam.T_b_c.q());
  const double rot_after = RotationErrorDeg(joint.q_b_c, cam.T_b_c.q());
  std::printf(
      "joint: %d iterations, rms %.3f px; camera rotations max %.3f -> %.3f deg, positions %.2f -> %.2f %%; "
      "R_b_c %.3f -> %.3f deg, td error %.2f -> %.2f ms\n",
      joint.iterations, joint.reprojection_rms_px, before.max_rot_deg, after.max_rot_deg, 100.0 * before.max_pos_rel,
      100.0 * after.max_pos_rel, rot_before, rot_after, 1e3 * std::abs(stage1.td - cam.td),
      1e3 * std::abs(joint.td - cam.td));
  EXPECT_LT(after.max_rot_deg, 0.6 * before.max_rot_deg);
  EXPECT_LT(after.max_pos_rel, 0.5 * before.max_pos_rel);
  EXPECT_LT(std::abs(joint.td - cam.td), 3e-3);
  EXPECT_LT(std::abs(joint.td - cam.td), 0.25 * std::abs(stage1.td - cam.td));
}

}  // namespace
}  // namespace vio
