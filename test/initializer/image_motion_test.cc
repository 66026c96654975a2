// MeasureImageMotion (the image side of the static-start test) on synthetic views of a textured
// floor: its noise floor, its response to genuine rotation and translation, and bad tracks.

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/core/draw_vector.h"
#include "vio/core/parallax.h"
#include "vio/core/se3.h"
#include "vio/core/so3.h"
#include "vio/initializer/image_motion.h"

namespace vio {
namespace {

constexpr double kFocalPx = 460.0;
constexpr double kFloorDepthM = 1.5;

// The floor seen by two cameras: the first at the origin looking along +z at a plane at depth
// kFloorDepthM, the second at T_c1_c2 (p_c1 = T_c1_c2 p_c2); features with per-coordinate
// Gaussian noise `noise_px` in both frames, `num_outliers` of them displaced by 20-40 px in the
// second frame (tracks that jumped).
struct ViewPair {
  TrackedFrame older, newer;
  double true_rms_px = 0.0;  ///< RMS of the noiseless displacements.
};

ViewPair MakeViews(const Pose& T_c1_c2, int num_features, double noise_px, int num_outliers, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(-0.6, 0.6);
  std::uniform_real_distribution<double> jump(20.0, 40.0);
  std::normal_distribution<double> normal(0.0, noise_px / kFocalPx);
  ViewPair views;
  const Pose T_c2_c1 = T_c1_c2.Inverse();
  double sum_sq = 0.0;
  for (int i = 0; i < num_features; ++i) {
    const Eigen::Vector2d xy1 = vio::DrawVector<2>(uniform, rng);
    const Eigen::Vector3d p_c1 = kFloorDepthM * xy1.homogeneous();
    const Eigen::Vector2d xy2 = (T_c2_c1 * p_c1).hnormalized();
    sum_sq += (xy2 - xy1).squaredNorm();
    FeatureObservation a, b;
    a.id = b.id = static_cast<FeatureId>(i);
    a.normalized = xy1 + vio::DrawVector<2>(normal, rng);
    b.normalized = xy2 + vio::DrawVector<2>(normal, rng);
    if (i < num_outliers) b.normalized.x() += jump(rng) / kFocalPx;
    views.older.features.push_back(a);
    views.newer.features.push_back(b);
  }
  views.older.t = 0.0;
  views.newer.t = 1.0;
  views.true_rms_px = kFocalPx * std::sqrt(sum_sq / num_features);
  return views;
}

double MotionPx(const ViewPair& v) {
  const ImageMotion m = MeasureImageMotion(v.older, v.newer);
  EXPECT_TRUE(m.valid);
  return kFocalPx * m.motion_rms;
}

// Under 1 px noise a still camera's mean feature displacement is ~1.8 px (what made a hovering
// platform look like moving); the fitted motion stays far below, and lower with more features.
TEST(ImageMotion, StillCameraUnderPixelNoiseShowsLittleMotion) {
  double mean_motion_100 = 0.0, mean_motion_400 = 0.0;
  constexpr int kTrials = 20;
  for (int trial = 0; trial < kTrials; ++trial) {
    const ViewPair v100 = MakeViews(Pose(), 100, 1.0, 0, 100 + trial);
    const ViewPair v400 = MakeViews(Pose(), 400, 1.0, 0, 200 + trial);
    EXPECT_GT(kFocalPx * ComputeParallax(v100.older, v100.newer).mean_normalized, 1.5);
    const double m100 = MotionPx(v100);
    const double m400 = MotionPx(v400);
    // Noise floor sqrt(8 * 2 / N) px before the noise part is removed: 0.4 px and 0.2 px.
    EXPECT_LT(m100, 0.8) << "trial " << trial;
    EXPECT_LT(m400, 0.4) << "trial " << trial;
    mean_motion_100 += m100 / kTrials;
    mean_motion_400 += m400 / kTrials;
  }
  EXPECT_LT(mean_motion_400, mean_motion_100);
  // The residual noise estimate is the displacement noise, sqrt(2) px per coordinate.
  const ViewPair v = MakeViews(Pose(), 400, 1.0, 0, 7);
  const ImageMotion m = MeasureImageMotion(v.older, v.newer);
  EXPECT_NEAR(kFocalPx * m.residual_sigma, std::sqrt(2.0), 0.2);
}

// Genuine motions of a few pixels, which the IMU variance cannot see when they are at constant
// rate: measured to within 0.3 px under 1 px noise.
TEST(ImageMotion, RotationAndTranslationAreMeasuredUnderNoise) {
  const std::vector<Pose> motions = {
      Pose(so3::ExpQuaternion(Eigen::Vector3d(0.006, 0.0, 0.0)), Eigen::Vector3d::Zero()),  // tilt, ~2.8 px
      Pose(so3::ExpQuaternion(Eigen::Vector3d(0.0, 0.0, 0.015)), Eigen::Vector3d::Zero()),  // about the axis
      Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.01, 0.0, 0.0)),                // 1 cm sideways
      Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.0, 0.02)),                // 2 cm towards the floor
      Pose(so3::ExpQuaternion(Eigen::Vector3d(0.003, -0.004, 0.006)), Eigen::Vector3d(0.006, 0.008, -0.008)),
  };
  for (size_t i = 0; i < motions.size(); ++i) {
    const ViewPair v = MakeViews(motions[i], 150, 1.0, 0, 300 + i);
    ASSERT_GT(v.true_rms_px, 2.0) << "motion " << i;
    EXPECT_NEAR(MotionPx(v), v.true_rms_px, 0.3) << "motion " << i;
  }
}

// Tracks that jumped by tens of pixels neither pass for motion nor hide it.
TEST(ImageMotion, BadTracksAreDownWeighted) {
  const ViewPair still = MakeViews(Pose(), 150, 0.3, 8, 400);
  EXPECT_LT(MotionPx(still), 0.5);
  const Pose tilt(so3::ExpQuaternion(Eigen::Vector3d(0.006, 0.0, 0.0)), Eigen::Vector3d::Zero());
  const ViewPair moving = MakeViews(tilt, 150, 0.3, 8, 401);
  EXPECT_NEAR(MotionPx(moving), moving.true_rms_px, 0.3);
}

TEST(ImageMotion, TooFewCommonFeaturesIsInvalid) {
  ViewPair v = MakeViews(Pose(), 7, 1.0, 0, 500);
  ImageMotion m = MeasureImageMotion(v.older, v.newer);
  EXPECT_FALSE(m.valid);
  EXPECT_EQ(m.num_common, 7);
  // Features are matched by id: renumbered ones have nothing in common.
  v = MakeViews(Pose(), 50, 1.0, 0, 501);
  for (FeatureObservation& f : v.newer.features) f.id += 1000;
  m = MeasureImageMotion(v.older, v.newer);
  EXPECT_FALSE(m.valid);
  EXPECT_EQ(m.num_common, 0);
}

}  // namespace
}  // namespace vio
