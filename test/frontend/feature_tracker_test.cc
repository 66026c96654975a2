// FeatureTracker on synthetic images with exactly known motion, plus its bad-input policy.

#include "vio/frontend/feature_tracker.h"

#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vio/core/parallax.h"
#include "vio/core/so3.h"
#include "vio/core/stats.h"

namespace vio {
namespace {

constexpr int kWidth = 752;
constexpr int kHeight = 480;
constexpr double kFx = 460.0;
constexpr double kFy = 455.0;
constexpr double kCx = 370.0;
constexpr double kCy = 245.0;
constexpr double kDt = 0.05;

std::unique_ptr<CameraModel> MakePinhole() {
  Eigen::VectorXd params(8);
  params << kFx, kFy, kCx, kCy, 0.0, 0.0, 0.0, 0.0;
  auto camera = CameraModel::Create(CameraModelType::kPinholeRadtan, kWidth, kHeight, params);
  CHECK(camera.ok()) << camera.status().message();
  return std::move(camera).value();
}

/// Smooth random texture (corners everywhere), larger than the image so that warps stay inside.
cv::Mat MakeTexture(int width, int height, int seed) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 2.5);
  cv::normalize(smooth, smooth, 10, 245, cv::NORM_MINMAX);
  cv::Mat out;
  smooth.convertTo(out, CV_8U);
  return out;
}

/// The camera-sized window of `texture` whose top-left corner is at (x0, y0), sub-pixel.
cv::Mat Crop(const cv::Mat& texture, double x0, double y0) {
  const cv::Mat A = (cv::Mat_<double>(2, 3) << 1, 0, -x0, 0, 1, -y0);
  cv::Mat out;
  cv::warpAffine(texture, out, A, cv::Size(kWidth, kHeight), cv::INTER_LANCZOS4, cv::BORDER_REFLECT);
  return out;
}

/// The view after rotating the camera by R_prev_curr, for a scene at infinity seen in `image`.
cv::Mat Rotate(const cv::Mat& image, const Eigen::Matrix3d& R_prev_curr) {
  Eigen::Matrix3d K;
  K << kFx, 0, kCx, 0, kFy, kCy, 0, 0, 1;
  // u_curr ~ K R_curr_prev K^-1 u_prev.
  const Eigen::Matrix3d H = K * R_prev_curr.transpose() * K.inverse();
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
  cv::Mat out;
  cv::warpPerspective(image, out, Hcv, image.size(), cv::INTER_LANCZOS4, cv::BORDER_REFLECT);
  return out;
}

FeatureTracker MakeTracker(const FrontendOptions& options = {}, const cv::Mat& mask = cv::Mat()) {
  auto tracker = FeatureTracker::Create(options, *MakePinhole(), mask);
  CHECK(tracker.ok()) << tracker.status().message();
  return std::move(tracker).value();
}

std::map<FeatureId, FeatureObservation> ById(const TrackedFrame& frame) {
  std::map<FeatureId, FeatureObservation> out;
  for (const auto& f : frame.features) out.emplace(f.id, f);
  return out;
}

TEST(FrontendOptions, DefaultsValidAndBadFieldsNamed) {
  EXPECT_TRUE(FrontendOptions().Validate().ok());
  FrontendOptions o;
  o.window_size_px = 20;
  EXPECT_NE(o.Validate().message().find("window_size_px"), std::string::npos);
  o = FrontendOptions();
  o.max_features = 0;
  EXPECT_NE(o.Validate().message().find("max_features"), std::string::npos);
  o = FrontendOptions();
  o.ransac_confidence = 1.0;
  EXPECT_NE(o.Validate().message().find("ransac_confidence"), std::string::npos);
  o = FrontendOptions();
  o.fb_threshold_px = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(o.Validate().message().find("fb_threshold_px"), std::string::npos);
}

TEST(FeatureTracker, CreateRejectsBadMask) {
  const cv::Mat wrong_size(100, 100, CV_8UC1, cv::Scalar(255));
  EXPECT_FALSE(FeatureTracker::Create({}, *MakePinhole(), wrong_size).ok());
  const cv::Mat wrong_type(kHeight, kWidth, CV_32F, cv::Scalar(1));
  EXPECT_FALSE(FeatureTracker::Create({}, *MakePinhole(), wrong_type).ok());
}

TEST(FeatureTracker, FirstFrameCoversTheImage) {
  FeatureTracker tracker = MakeTracker();
  const auto frame = tracker.Process(0.0, MakeTexture(kWidth, kHeight, 1));
  ASSERT_TRUE(frame.ok()) << frame.status().message();
  const FrontendOptions& o = tracker.options();
  EXPECT_EQ(static_cast<int>(frame->features.size()), o.max_features);
  EXPECT_TRUE(frame->stats.reset);
  EXPECT_EQ(frame->stats.detected, o.max_features);
  std::set<int> cells;
  for (size_t i = 0; i < frame->features.size(); ++i) {
    const auto& f = frame->features[i];
    EXPECT_EQ(f.track_length, 1);
    EXPECT_TRUE(f.velocity.isZero());
    if (i > 0) {
      EXPECT_GT(f.id, frame->features[i - 1].id);
    }
    cells.insert(static_cast<int>(f.pixel.y() / (kHeight / 5.0)) * 8 + static_cast<int>(f.pixel.x() / (kWidth / 8.0)));
    for (size_t j = 0; j < i; ++j) {
      // Sub-pixel refinement may move each corner by up to 2^detection_level pixels after the
      // spacing test.
      EXPECT_GE((f.pixel - frame->features[j].pixel).norm(), o.min_distance_px - 1 - 2 * (1 << o.detection_level));
    }
  }
  EXPECT_EQ(static_cast<int>(cells.size()), o.grid_cols * o.grid_rows);
}

TEST(FeatureTracker, TracksSubpixelTranslationAccurately) {
  const cv::Mat texture = MakeTexture(kWidth + 200, kHeight + 200, 2);
  FeatureTracker tracker = MakeTracker();
  const Eigen::Vector2d step(1.37, -0.64);  // image motion per frame, pixels
  std::map<FeatureId, FeatureObservation> first;
  std::vector<double> errors_px;
  std::vector<double> velocity_errors_px;  // per-frame velocity error, scaled back to pixels
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector2d origin = Eigen::Vector2d(100, 100) - k * step;
    const auto frame = tracker.Process(k * kDt, Crop(texture, origin.x(), origin.y()));
    ASSERT_TRUE(frame.ok());
    if (k == 0) {
      first = ById(*frame);
      continue;
    }
    EXPECT_EQ(frame->stats.rejected_ransac, 0);
    for (const auto& f : frame->features) {
      const auto it = first.find(f.id);
      if (it == first.end()) continue;
      errors_px.push_back((f.pixel - (it->second.pixel + k * step)).norm());
      EXPECT_EQ(f.track_length, k + 1);
      const Eigen::Vector2d v_px(f.velocity.x() * kFx * kDt, f.velocity.y() * kFy * kDt);
      velocity_errors_px.push_back((v_px - step).norm());
    }
  }
  ASSERT_GT(errors_px.size(), 9u * 120u);
  // Accumulated over 9 frames; the worst are features whose LK window reaches past the image edge.
  EXPECT_LT(Percentile(errors_px, 0.5), 0.05);
  EXPECT_LT(Percentile(errors_px, 0.95), 0.1);
  EXPECT_LT(Percentile(errors_px, 1.0), 0.5);
  EXPECT_LT(Percentile(velocity_errors_px, 0.5), 0.05);
}

TEST(FeatureTracker, RansacRejectsAnIndependentlyMovingPatch) {
  const cv::Mat texture = MakeTexture(kWidth + 200, kHeight + 200, 3);
  const cv::Mat patch_texture = MakeTexture(360, 360, 4);
  const cv::Rect patch(280, 130, 220, 220);
  FeatureTracker tracker = MakeTracker();
  auto render = [&](int k) {
    cv::Mat image = Crop(texture, 100 + 1.5 * k, 100);
    // The patch spins against the translating background. (A second translation would not do: a
    // camera moving along the difference of the two flows explains both.)
    const cv::Mat spin = cv::getRotationMatrix2D(cv::Point2f(180, 180), 8.0 * k, 1.0);
    cv::Mat spun;
    cv::warpAffine(patch_texture, spun, spin, patch_texture.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    spun(cv::Rect(70, 70, patch.width, patch.height)).copyTo(image(patch));
    return image;
  };
  const auto first = tracker.Process(0.0, render(0));
  ASSERT_TRUE(first.ok());
  std::set<FeatureId> inside;
  for (const auto& f : first->features) {
    // Features well inside the patch (the LK window must not see the patch border).
    if (f.pixel.x() > patch.x + 15 && f.pixel.x() < patch.x + patch.width - 15 && f.pixel.y() > patch.y + 15 &&
        f.pixel.y() < patch.y + patch.height - 15) {
      inside.insert(f.id);
    }
  }
  ASSERT_GE(inside.size(), 12u);
  const auto second = tracker.Process(kDt, render(1));
  ASSERT_TRUE(second.ok());
  // A patch feature whose motion happens to run along its epipolar line cannot be told from an
  // inlier, nor can one whose window slid onto the background; so a few may survive, most must not.
  int kept = 0;
  for (const auto& f : second->features) kept += static_cast<int>(inside.count(f.id));
  EXPECT_LE(kept, static_cast<int>(inside.size()) / 3) << inside.size() << " features on the patch";
  const FrameStats& st = second->stats;
  EXPECT_GE(st.rejected_ransac + st.rejected_fb + st.lost_klt, static_cast<int>(inside.size()) - kept);
  EXPECT_GE(st.rejected_ransac, static_cast<int>(inside.size()) / 4);
  EXPECT_GT(second->stats.tracked, 100);
}

TEST(FeatureTracker, MaskExcludesRegion) {
  cv::Mat mask(kHeight, kWidth, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 0, kWidth / 2, kHeight)).setTo(0);
  FeatureTracker tracker = MakeTracker({}, mask);
  const cv::Mat texture = MakeTexture(kWidth + 200, kHeight + 200, 5);
  for (int k = 0; k < 5; ++k) {
    // Content moves left: tracks reaching the masked half are dropped.
    const auto frame = tracker.Process(k * kDt, Crop(texture, 100 + 4.0 * k, 100));
    ASSERT_TRUE(frame.ok());
    EXPECT_GT(frame->features.size(), 40u);
    for (const auto& f : frame->features) EXPECT_GE(f.pixel.x(), 0.5 * kWidth - 0.5);
  }
}

TEST(FeatureTracker, RotationPredictionBridgesLargeMotion) {
  FrontendOptions options;
  options.pyramid_levels = 0;  // without a pyramid, LK alone cannot follow 30 px
  options.detection_level = 0;
  const cv::Mat first = MakeTexture(kWidth, kHeight, 6);
  const Eigen::Matrix3d R_prev_curr = so3::Exp(Eigen::Vector3d(0.01, 30.0 / kFx, 0.02));
  const cv::Mat second = Rotate(first, R_prev_curr);

  FeatureTracker plain = MakeTracker(options);
  ASSERT_TRUE(plain.Process(0.0, first).ok());
  const auto without = plain.Process(kDt, second);
  ASSERT_TRUE(without.ok());

  FeatureTracker aided = MakeTracker(options);
  const auto f0 = aided.Process(0.0, first);
  ASSERT_TRUE(f0.ok());
  const Eigen::Quaterniond q(R_prev_curr);
  const auto with = aided.Process(kDt, second, q);
  ASSERT_TRUE(with.ok());
  EXPECT_LT(without->stats.tracked, 30);
  EXPECT_GT(with->stats.tracked, 100);

  // All the motion is rotation: compensated parallax vanishes, raw parallax is ~30 px.
  const ParallaxResult raw = ComputeParallax(*f0, *with);
  const ParallaxResult compensated = ComputeParallax(*f0, *with, q);
  EXPECT_EQ(raw.num_common, with->stats.tracked);
  EXPECT_GT(raw.mean_normalized * aided.focal_length_px(), 25.0);
  EXPECT_LT(compensated.mean_normalized * aided.focal_length_px(), 0.15);
  EXPECT_GT(compensated.num_common, 100);
}

TEST(FeatureTracker, BadInputIsAnErrorAndKeepsTracks) {
  const cv::Mat texture = MakeTexture(kWidth + 200, kHeight + 200, 7);
  FeatureTracker tracker = MakeTracker();
  ASSERT_TRUE(tracker.Process(1.0, Crop(texture, 100, 100)).ok());

  const cv::Mat good = Crop(texture, 101, 100);
  EXPECT_FALSE(tracker.Process(1.05, cv::Mat()).ok());
  EXPECT_FALSE(tracker.Process(1.05, cv::Mat(kHeight / 2, kWidth, CV_8UC1, cv::Scalar(0))).ok());
  cv::Mat as16;
  good.convertTo(as16, CV_16U, 256);
  EXPECT_FALSE(tracker.Process(1.05, as16).ok());
  cv::Mat as_color;
  cv::cvtColor(good, as_color, cv::COLOR_GRAY2BGR);
  const auto color = tracker.Process(1.05, as_color);
  ASSERT_FALSE(color.ok());
  EXPECT_NE(color.status().message().find("CV_8UC1"), std::string::npos);
  EXPECT_FALSE(tracker.Process(std::numeric_limits<double>::quiet_NaN(), good).ok());
  const auto stale = tracker.Process(1.0, good);
  ASSERT_FALSE(stale.ok());
  EXPECT_NE(stale.status().message().find("not after"), std::string::npos);
  EXPECT_FALSE(tracker.Process(0.5, good).ok());

  // None of the rejected frames disturbed the tracks.
  const auto next = tracker.Process(1.05, good);
  ASSERT_TRUE(next.ok());
  EXPECT_FALSE(next->stats.reset);
  EXPECT_GT(next->stats.tracked, 140);
  for (const auto& f : next->features) {
    if (f.id < 150) {
      EXPECT_EQ(f.track_length, 2) << "id " << f.id << " at " << f.pixel.transpose();
    }
  }
}

TEST(FeatureTracker, TimeGapResetsTracksWithFreshIds) {
  const cv::Mat texture = MakeTexture(kWidth + 200, kHeight + 200, 8);
  FeatureTracker tracker = MakeTracker();
  const auto a = tracker.Process(0.0, Crop(texture, 100, 100));
  ASSERT_TRUE(a.ok());
  const auto b = tracker.Process(tracker.options().max_frame_gap_s + 0.01, Crop(texture, 100, 100));
  ASSERT_TRUE(b.ok());
  EXPECT_TRUE(b->stats.reset);
  EXPECT_EQ(b->stats.tracked, 0);
  EXPECT_GT(b->features.front().id, a->features.back().id);

  // An explicit reset also forgets the time, so a sequence can be replayed.
  tracker.Reset();
  const auto c = tracker.Process(0.0, Crop(texture, 100, 100));
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->stats.reset);
}

TEST(FeatureTracker, UntexturedImageGivesNoFeaturesAndNoCrash) {
  FeatureTracker tracker = MakeTracker();
  const cv::Mat flat(kHeight, kWidth, CV_8UC1, cv::Scalar(128));
  for (int k = 0; k < 3; ++k) {
    const auto frame = tracker.Process(k * kDt, flat);
    ASSERT_TRUE(frame.ok());
    EXPECT_TRUE(frame->features.empty());
  }
  // Texture appearing later is picked up.
  const auto frame = tracker.Process(3 * kDt, MakeTexture(kWidth, kHeight, 9));
  ASSERT_TRUE(frame.ok());
  EXPECT_EQ(static_cast<int>(frame->features.size()), tracker.options().max_features);
}

TEST(FeatureTracker, ClaheOptionTracksDarkImages) {
  FrontendOptions options;
  options.clahe_enabled = true;
  FeatureTracker tracker = MakeTracker(options);
  const cv::Mat texture = MakeTexture(kWidth + 200, kHeight + 200, 10);
  for (int k = 0; k < 3; ++k) {
    cv::Mat dark;
    Crop(texture, 100 + k, 100).convertTo(dark, CV_8U, 0.08);  // contrast of about 20 grey levels
    const auto frame = tracker.Process(k * kDt, dark);
    ASSERT_TRUE(frame.ok());
    if (k > 0) {
      EXPECT_GT(frame->stats.tracked, 120);
    }
  }
}

}  // namespace
}  // namespace vio
