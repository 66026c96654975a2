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
    TrackedFrame out;
    out.t = seq.ToSeconds(f->t_ns);
    for (const sim::FeatureObservation& o : f->obs) {
      FeatureObservation obs;
      obs.id = o.landmark_id;
      obs.pixel = noisy ? o.uv_noisy : o.uv_ideal;
      if (!camera->PixelToNormalized(obs.pixel, &obs.normalized)) continue;
      out.features.push_back(obs);
    }
    frames->push_back(out);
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
  // With 1 px noise the bundle adjustment converges (more iterations change nothing) to a slow
  // rotation drift of about 0.02 deg per keyframe along the window (0.5-0.7 deg after 25
  // keyframes on these seeds): what these tracks determine. Before the homography hypotheses and
  // third-view check, two of these three seeds fell into the mirrored planar solution (> 40 deg).
  EXPECT_LT(e.max_rot_deg, c.noisy ? 0.8 : 0.01);
  EXPECT_LT(e.max_pos_rel, c.noisy ? 0.02 : 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Sim, SfmOnHuangCircle,
                         ::testing::Values(SfmCase{0.05, 21, true}, SfmCase{0.0, 12, true}, SfmCase{-0.1, 13, true},
                                           SfmCase{0.05, 12, false}),
                         [](const ::testing::TestParamInfo<SfmCase>& param_info) {
                           return SfmCaseName(param_info.param);
                         });

}  // namespace
}  // namespace vio
