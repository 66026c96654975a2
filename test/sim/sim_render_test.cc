// Rendering: texture filtering, geometry of the rendered image against the camera model.

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vio/core/so3.h"
#include "vio/sim/render.h"
#include "vio/sim/scene.h"
#include "vio/sim/simulator.h"

namespace vio::sim {
namespace {

constexpr int kWallXMax = 3;

Scene SingleLevelRoom(double cell_m) {
  TextureOptions texture;
  texture.levels = 1;
  texture.base_cell_m = cell_m;
  return Scene::Create(Eigen::Vector3d(-4, -4, 0), Eigen::Vector3d(4, 4, 4), texture, 7).value();
}

/// A camera at about 3.7 m from the x = 4 wall, looking at it with some roll, pitch and yaw.
Pose CameraFacingWallXMax() {
  Eigen::Matrix3d R_w_c;
  R_w_c.col(0) = Eigen::Vector3d(0, -1, 0);  // x right
  R_w_c.col(1) = Eigen::Vector3d(0, 0, -1);  // y down
  R_w_c.col(2) = Eigen::Vector3d(1, 0, 0);   // z forward
  return Pose(R_w_c * so3::Exp(Eigen::Vector3d(0.08, -0.12, 0.2)), Eigen::Vector3d(0.3, -0.2, 1.7));
}

TEST(SimRenderTest, FilteredTextureIsTheAreaAverage) {
  const Scene scene = SingleLevelRoom(0.25);
  for (const Eigen::Vector2d& ab :
       {Eigen::Vector2d(1.23, 2.71), Eigen::Vector2d(3.0, 1.0), Eigen::Vector2d(0.51, 0.2)}) {
    const double w = 0.1;  // < half a cell: exact box filter
    constexpr int kSamples = 200;
    double sum = 0.0;
    for (int i = 0; i < kSamples; ++i) {
      for (int j = 0; j < kSamples; ++j) {
        sum += scene.Intensity(kWallXMax, ab.x() - w / 2 + w * (i + 0.5) / kSamples,
                               ab.y() - w / 2 + w * (j + 0.5) / kSamples, 0.0);
      }
    }
    EXPECT_NEAR(scene.Intensity(kWallXMax, ab.x(), ab.y(), w), sum / (kSamples * kSamples), 0.5);
  }
  // A footprint of a whole cell or more gives the texture's mean grey (min + max) / 2.
  EXPECT_NEAR(scene.Intensity(kWallXMax, 1.0, 1.0, 0.3), 0.5 * (20.0 + 235.0), 1e-3);
}

TEST(SimRenderTest, CellCornersAppearWhereTheCameraModelProjectsThem) {
  const Scene scene = SingleLevelRoom(0.25);
  const CameraCalibration camera = EurocCam0().calibration;  // real radial-tangential distortion
  const auto renderer = Renderer::Create(camera);
  ASSERT_TRUE(renderer.ok()) << renderer.status().message();
  EXPECT_GT(renderer->valid_fraction(), 0.99);
  const Pose T_w_c = CameraFacingWallXMax();
  cv::Mat image;
  renderer->Render(scene, T_w_c, &image);
  ASSERT_EQ(image.cols, 752);
  ASSERT_EQ(image.rows, 480);
  const auto model = camera.MakeModel().value();
  const SceneFace& face = scene.face(kWallXMax);
  const double cell = 0.25;
  int tested = 0;
  double worst = 0.0;
  for (int i = 1; i * cell < face.size_a; ++i) {
    for (int j = 1; j * cell < face.size_b; ++j) {
      const double a = i * cell, b = j * cell;
      Eigen::Vector2d uv;
      if (!model->Project(T_w_c.Inverse() * scene.FacePoint(kWallXMax, a, b), &uv) || !model->InImage(uv, 12.0))
        continue;
      // cornerSubPix is unbiased on saddle points (checkerboard-like junctions: opposite cells
      // alike, neighbours different) but not on general 4-grey junctions, so only those are used.
      const double h = cell / 2;
      const double c00 = scene.Intensity(kWallXMax, a - h, b - h, 0), c10 = scene.Intensity(kWallXMax, a + h, b - h, 0);
      const double c01 = scene.Intensity(kWallXMax, a - h, b + h, 0), c11 = scene.Intensity(kWallXMax, a + h, b + h, 0);
      if (std::abs(c00 - c11) > 25.0 || std::abs(c01 - c10) > 25.0 || std::abs(c00 - c01) < 60.0) continue;
      std::vector<cv::Point2f> corner = {
          cv::Point2f(static_cast<float>(uv.x() + 0.8), static_cast<float>(uv.y() - 0.7))};
      cv::cornerSubPix(image, corner, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
      const double error = std::hypot(corner[0].x - uv.x(), corner[0].y - uv.y());
      EXPECT_LT(error, 0.3) << "corner (" << a << ", " << b << ") at " << uv.transpose();
      worst = std::max(worst, error);
      ++tested;
    }
  }
  EXPECT_GE(tested, 10);
  RecordProperty("worst_corner_error_px", std::to_string(worst));
}

TEST(SimRenderTest, RenderingIsDeterministicAndSeedDependent) {
  TextureOptions texture;
  const Scene a = Scene::Create(Eigen::Vector3d(-4, -4, 0), Eigen::Vector3d(4, 4, 4), texture, 1).value();
  const Scene b = Scene::Create(Eigen::Vector3d(-4, -4, 0), Eigen::Vector3d(4, 4, 4), texture, 2).value();
  const auto renderer = Renderer::Create(EurocCam0().calibration).value();
  cv::Mat first, second, other;
  renderer.Render(a, CameraFacingWallXMax(), &first);
  renderer.Render(a, CameraFacingWallXMax(), &second);
  renderer.Render(b, CameraFacingWallXMax(), &other);
  EXPECT_EQ(cv::norm(first, second, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(first, other, cv::NORM_L1) / first.total(), 10.0);
}

TEST(SimRenderTest, MultiScaleTextureHasManyCorners) {
  const Scene scene = Scene::Create(Eigen::Vector3d(-4, -4, 0), Eigen::Vector3d(4, 4, 4), TextureOptions(), 3).value();
  const auto renderer = Renderer::Create(EurocCam0().calibration).value();
  for (const double distance_m : {0.6, 3.7}) {
    cv::Mat image;
    const Pose T = CameraFacingWallXMax();
    renderer.Render(scene, Pose(T.q(), Eigen::Vector3d(4.0 - distance_m, -0.2, 1.7)), &image);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(image, corners, 1000, 0.01, 10);
    EXPECT_GT(corners.size(), 200u) << "at " << distance_m << " m";
  }
}

TEST(SimRenderTest, ExposureGainScalesGreyValues) {
  const Scene scene = SingleLevelRoom(0.25);
  const auto renderer = Renderer::Create(EurocCam0().calibration).value();
  cv::Mat normal, dark;
  renderer.Render(scene, CameraFacingWallXMax(), &normal, 1.0);
  renderer.Render(scene, CameraFacingWallXMax(), &dark, 0.5);
  EXPECT_NEAR(cv::mean(dark)[0], 0.5 * cv::mean(normal)[0], 1.0);
}

TEST(SimRenderTest, SceneRejectsBadOptions) {
  TextureOptions texture;
  texture.levels = 0;
  EXPECT_FALSE(Scene::Create(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), texture, 1).ok());
  EXPECT_FALSE(Scene::Create(Eigen::Vector3d::Ones(), Eigen::Vector3d::Zero(), TextureOptions(), 1).ok());
  CameraCalibration bad = EurocCam0().calibration;
  bad.params.resize(3);
  EXPECT_FALSE(Renderer::Create(bad).ok());
}

}  // namespace
}  // namespace vio::sim
