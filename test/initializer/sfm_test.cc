// Stage 0 alone on feature-level simulated data: accuracy of the up-to-scale camera poses against
// the truth (first keyframe aligned by construction, scale aligned by least squares); the analytic
// Jacobians of the bundle adjustments' reprojection factor.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include "sim_fixture.h"
#include "vio/core/draw_vector.h"
#include "vio/core/imu_buffer.h"
#include "vio/initializer/gyro_alignment.h"
#include "vio/initializer/sfm.h"
#include "vio/initializer/sfm_reprojection_factor.h"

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

/// The factor's residual and Jacobians at q (x, y, z, w), t, p.
struct FactorEvaluation {
  Eigen::Vector2d residual;
  Eigen::Matrix<double, 2, 4, Eigen::RowMajor> d_q;
  Eigen::Matrix<double, 2, 3, Eigen::RowMajor> d_t;
  Eigen::Matrix<double, 2, 3, Eigen::RowMajor> d_p;
};

FactorEvaluation Evaluate(const SfmReprojectionFactor& factor, const Eigen::Vector4d& q, const Eigen::Vector3d& t,
                          const Eigen::Vector3d& p) {
  FactorEvaluation e;
  const double* parameters[3] = {q.data(), t.data(), p.data()};
  double* jacobians[3] = {e.d_q.data(), e.d_t.data(), e.d_p.data()};
  EXPECT_TRUE(factor.Evaluate(parameters, e.residual.data(), jacobians));
  return e;
}

TEST(SfmReprojectionFactor, AnalyticJacobiansMatchNumericDifferentiation) {
  constexpr double kStep = 1e-6;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    // Ambient coordinates: the Jacobian holds off the unit sphere too, so q is drawn unnormalized;
    // the point lies in front of the camera.
    const Eigen::Vector4d q = vio::DrawVector<4>(u, rng);
    const Eigen::Vector3d t = vio::DrawVector<3>(u, rng) * 0.3;
    const Eigen::Vector3d p = vio::DrawVector<3>(u, rng) + Eigen::Vector3d(0.0, 0.0, 4.0);
    const SfmReprojectionFactor factor(vio::DrawVector<2>(u, rng) * 0.5, 0.002 + 0.001 * (u(rng) + 1.0));
    const FactorEvaluation e = Evaluate(factor, q, t, p);
    Eigen::Matrix<double, 2, 4> num_q;
    Eigen::Matrix<double, 2, 3> num_t, num_p;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector4d d = Eigen::Vector4d::Unit(i) * kStep;
      num_q.col(i) = (Evaluate(factor, q + d, t, p).residual - Evaluate(factor, q - d, t, p).residual) / (2 * kStep);
    }
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = Eigen::Vector3d::Unit(i) * kStep;
      num_t.col(i) = (Evaluate(factor, q, t + d, p).residual - Evaluate(factor, q, t - d, p).residual) / (2 * kStep);
      num_p.col(i) = (Evaluate(factor, q, t, p + d).residual - Evaluate(factor, q, t, p - d).residual) / (2 * kStep);
    }
    EXPECT_LT((num_q - e.d_q).norm(), 1e-6 * (1.0 + num_q.norm())) << "trial " << trial;
    EXPECT_LT((num_t - e.d_t).norm(), 1e-6 * (1.0 + num_t.norm())) << "trial " << trial;
    EXPECT_LT((num_p - e.d_p).norm(), 1e-6 * (1.0 + num_p.norm())) << "trial " << trial;
  }
}

TEST(SfmReprojectionFactor, ResidualIsTheProjectionErrorOverSigma) {
  // A point straight ahead of a camera turned 90 deg about y: p_c = R p + t by hand.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d t(0.1, -0.2, 0.3);
  const Eigen::Vector3d p(-2.0, 0.5, 1.0);  // R p = (1, 0.5, 2)
  const Eigen::Vector2d xy(0.4, 0.2);
  const double sigma = 0.01;
  const FactorEvaluation e = Evaluate(SfmReprojectionFactor(xy, sigma), q.coeffs(), t, p);
  const Eigen::Vector3d p_c = q * p + t;
  EXPECT_NEAR(p_c.z(), 2.3, 1e-12);
  EXPECT_NEAR(e.residual.x(), (p_c.x() / p_c.z() - xy.x()) / sigma, 1e-9);
  EXPECT_NEAR(e.residual.y(), (p_c.y() / p_c.z() - xy.y()) / sigma, 1e-9);
}

TEST(SfmReprojectionFactor, ComposesWithTheSfmQuaternionManifold) {
  // The tangent Jacobian (ambient times plus Jacobian) against central differences along
  // EigenQuaternionManifold's Plus at a unit quaternion, as the SfM's bundle adjustment uses it.
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr double kStep = 1e-6;
  const SfmReprojectionFactor factor(Eigen::Vector2d(0.1, -0.05), 0.002);
  const Eigen::Vector4d q = vio::DrawVector<4>(u, rng).normalized();
  const Eigen::Vector3d t(0.2, 0.1, -0.1);
  const Eigen::Vector3d p(0.3, -0.4, 3.0);
  const ceres::EigenQuaternionManifold manifold;
  Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus_jacobian;
  ASSERT_TRUE(manifold.PlusJacobian(q.data(), plus_jacobian.data()));
  Eigen::Matrix<double, 2, 3> num;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector4d plus, minus;
    const Eigen::Vector3d d = Eigen::Vector3d::Unit(i) * kStep;
    const Eigen::Vector3d neg_d = -d;
    ASSERT_TRUE(manifold.Plus(q.data(), d.data(), plus.data()));
    ASSERT_TRUE(manifold.Plus(q.data(), neg_d.data(), minus.data()));
    num.col(i) = (Evaluate(factor, plus, t, p).residual - Evaluate(factor, minus, t, p).residual) / (2 * kStep);
  }
  const Eigen::Matrix<double, 2, 3> analytic = Evaluate(factor, q, t, p).d_q * plus_jacobian;
  EXPECT_LT((num - analytic).norm(), 1e-6 * (1.0 + num.norm()));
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
