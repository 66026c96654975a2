#include "vio/core/camera.h"

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/numeric_diff.h"

namespace vio {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfPi = 0.5 * kPi;

// EuRoC MAV cam0 (sensor.yaml).
Eigen::VectorXd EurocCam0Params() {
  Eigen::VectorXd p(8);
  p << 458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05;
  return p;
}

// A TUM-VI-like fisheye (about 190 degrees across the diagonal).
Eigen::VectorXd FisheyeParams() {
  Eigen::VectorXd p(8);
  p << 190.98, 190.98, 254.93, 256.90, 0.00348, 0.000716, -0.00205, 0.000203;
  return p;
}

std::unique_ptr<CameraModel> MakeCamera(CameraModelType type, int width, int height, const Eigen::VectorXd& params) {
  auto camera = CameraModel::Create(type, width, height, params);
  CHECK(camera.ok()) << camera.status().message();
  return std::move(camera).value();
}

std::unique_ptr<CameraModel> EurocCam0() {
  return MakeCamera(CameraModelType::kPinholeRadtan, 752, 480, EurocCam0Params());
}
std::unique_ptr<CameraModel> Fisheye() {
  return MakeCamera(CameraModelType::kKannalaBrandt, 512, 512, FisheyeParams());
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(CameraModelTypeTest, NamesRoundTripAndUnknownNamesListTheValidOnes) {
  for (CameraModelType type : {CameraModelType::kPinholeRadtan, CameraModelType::kKannalaBrandt}) {
    const auto parsed = CameraModelTypeFromString(ToString(type));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, type);
  }
  EXPECT_EQ(ToString(CameraModelType::kPinholeRadtan), "pinhole-radtan");
  EXPECT_EQ(ToString(CameraModelType::kKannalaBrandt), "kannala-brandt");
  const auto unknown = CameraModelTypeFromString("equidistant");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.status().message(), HasSubstr("'equidistant'"));
  EXPECT_THAT(unknown.status().message(), HasSubstr("pinhole-radtan"));
  EXPECT_THAT(unknown.status().message(), HasSubstr("kannala-brandt"));
}

TEST(CameraCreateTest, RejectsBadInputWithAMessageNamingTheField) {
  const auto error_of = [](CameraModelType type, int width, int height, const Eigen::VectorXd& params) {
    const auto camera = CameraModel::Create(type, width, height, params);
    EXPECT_FALSE(camera.ok());
    return camera.ok() ? std::string() : camera.status().message();
  };
  const CameraModelType radtan = CameraModelType::kPinholeRadtan;
  const CameraModelType kb = CameraModelType::kKannalaBrandt;

  EXPECT_THAT(error_of(radtan, 752, 480, Eigen::VectorXd::Ones(5)), HasSubstr("fx fy cx cy k1 k2 p1 p2"));
  EXPECT_THAT(error_of(radtan, 752, 480, Eigen::VectorXd::Ones(5)), HasSubstr("got 5"));
  EXPECT_THAT(error_of(kb, 512, 512, Eigen::VectorXd::Ones(9)), HasSubstr("fx fy cx cy k1 k2 k3 k4"));

  Eigen::VectorXd params = EurocCam0Params();
  params[1] = 0.0;
  EXPECT_THAT(error_of(radtan, 752, 480, params), HasSubstr("fy must be > 0"));
  params = EurocCam0Params();
  params[0] = -458.0;
  EXPECT_THAT(error_of(radtan, 752, 480, params), HasSubstr("fx must be > 0"));
  params = FisheyeParams();
  params[6] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(error_of(kb, 512, 512, params), HasSubstr("k3 is not finite"));
  params = EurocCam0Params();
  params[2] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(error_of(radtan, 752, 480, params), HasSubstr("cx is not finite"));
  EXPECT_THAT(error_of(radtan, 0, 480, EurocCam0Params()), HasSubstr("width=0"));
  EXPECT_THAT(error_of(kb, 512, -1, FisheyeParams()), HasSubstr("height=-1"));
  EXPECT_THAT(error_of(static_cast<CameraModelType>(7), 512, 512, FisheyeParams()), HasSubstr("valid models"));

  const auto good = CameraModel::Create(radtan, 752, 480, EurocCam0Params());
  ASSERT_TRUE(good.ok()) << good.status().message();
  EXPECT_EQ((*good)->type(), radtan);
  EXPECT_EQ((*good)->num_params(), 8);
  EXPECT_EQ((*good)->width(), 752);
  EXPECT_EQ((*good)->height(), 480);
}

TEST(PinholeRadtanTest, ProjectsAHandCheckedPoint) {
  const auto camera = EurocCam0();
  // p = (0.4, -0.25, 1.6): x = 0.25, y = -0.15625, r2 = 0.0869140625,
  // radial = 1 + k1 r2 + k2 r2^2 = 0.975926540642271,
  // xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2), yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y.
  const double x = 0.25;
  const double y = -0.15625;
  const double r2 = 0.0869140625;
  const Eigen::VectorXd k = EurocCam0Params();
  const double radial = 1.0 + k[4] * r2 + k[5] * r2 * r2;
  EXPECT_NEAR(radial, 0.975926540642271, 1e-15);
  const double xd = x * radial + 2.0 * k[6] * x * y + k[7] * (r2 + 2.0 * x * x);
  const double yd = y * radial + k[6] * (r2 + 2.0 * y * y) + 2.0 * k[7] * x * y;
  Eigen::Vector2d uv;
  ASSERT_TRUE(camera->Project(Eigen::Vector3d(0.4, -0.25, 1.6), &uv));
  EXPECT_NEAR(uv.x(), k[0] * xd + k[2], 1e-12);
  EXPECT_NEAR(uv.y(), k[1] * yd + k[3], 1e-12);
  EXPECT_NEAR(uv.x(), 479.11292856425797, 1e-9);
  EXPECT_NEAR(uv.y(), 178.6539963795014, 1e-9);
}

TEST(KannalaBrandtTest, ProjectsAHandCheckedPoint) {
  const auto camera = Fisheye();
  // p = (0.4, -0.25, 1.6): theta = atan2(|(0.4, -0.25)|, 1.6) = 0.28669030913929394,
  // theta_d = theta (1 + k1 th^2 + k2 th^4 + k3 th^6 + k4 th^8) = 0.28677337299662864.
  Eigen::Vector2d uv;
  ASSERT_TRUE(camera->Project(Eigen::Vector3d(0.4, -0.25, 1.6), &uv));
  const double r = std::hypot(0.4, 0.25);
  EXPECT_NEAR(uv.x(), 190.98 * 0.28677337299662864 * 0.4 / r + 254.93, 1e-9);
  EXPECT_NEAR(uv.y(), 190.98 * 0.28677337299662864 * -0.25 / r + 256.90, 1e-9);
  EXPECT_NEAR(uv.x(), 301.37315311489857, 1e-9);
  EXPECT_NEAR(uv.y(), 227.87302930318836, 1e-9);
  // On the optical axis the pixel is the principal point.
  ASSERT_TRUE(camera->Project(Eigen::Vector3d(0.0, 0.0, 2.0), &uv));
  EXPECT_NEAR(uv.x(), 254.93, 1e-12);
  EXPECT_NEAR(uv.y(), 256.90, 1e-12);
}

// Every pixel of a grid over the whole image unprojects and projects back onto itself.
void ExpectPixelRoundTrip(const CameraModel& camera, int step, int* num_failed_unprojections) {
  *num_failed_unprojections = 0;
  double worst_px = 0.0;
  for (int v = 0; v < camera.height(); v += step) {
    for (int u = 0; u < camera.width(); u += step) {
      const Eigen::Vector2d uv(u, v);
      Eigen::Vector3d bearing;
      if (!camera.Unproject(uv, &bearing)) {
        ++*num_failed_unprojections;
        continue;
      }
      EXPECT_NEAR(bearing.norm(), 1.0, 1e-14);
      Eigen::Vector2d back;
      ASSERT_TRUE(camera.Project(3.7 * bearing, &back)) << "pixel " << uv.transpose();
      worst_px = std::max(worst_px, (back - uv).norm());
    }
  }
  EXPECT_LT(worst_px, 1e-9) << ToString(camera.type());
}

TEST(PinholeRadtanTest, UnprojectInvertsProjectOverTheWholeImage) {
  const auto camera = EurocCam0();
  int failed = 0;
  ExpectPixelRoundTrip(*camera, 4, &failed);
  EXPECT_EQ(failed, 0);
  // Outside the image too, e.g. the corners of a 20% border.
  Eigen::Vector3d bearing;
  EXPECT_TRUE(camera->Unproject(Eigen::Vector2d(-150.0, -96.0), &bearing));
  EXPECT_TRUE(camera->Unproject(Eigen::Vector2d(900.0, 576.0), &bearing));
}

TEST(KannalaBrandtTest, UnprojectInvertsProjectOverTheWholeImageInFrontOfTheCamera) {
  const auto camera = Fisheye();
  int failed = 0;
  ExpectPixelRoundTrip(*camera, 4, &failed);
  // Only pixels beyond 90 degrees from the axis (the image corners of this lens) are rejected.
  const Eigen::VectorXd k = FisheyeParams();
  const double t2 = kHalfPi * kHalfPi;
  const double max_theta_d = kHalfPi * (1.0 + t2 * (k[4] + t2 * (k[5] + t2 * (k[6] + t2 * k[7]))));
  int beyond_90 = 0;
  for (int v = 0; v < camera->height(); v += 4) {
    for (int u = 0; u < camera->width(); u += 4) {
      if (std::hypot((u - k[2]) / k[0], (v - k[3]) / k[1]) >= max_theta_d) ++beyond_90;
    }
  }
  EXPECT_EQ(failed, beyond_90);
  EXPECT_GT(beyond_90, 0);
}

TEST(CameraTest, ProjectThenUnprojectRecoversTheBearing) {
  std::mt19937 rng(3);
  for (const auto& camera : {EurocCam0(), Fisheye()}) {
    // Directions up to 60 (radtan) / 85 (fisheye) degrees from the axis.
    const double max_angle = camera->type() == CameraModelType::kPinholeRadtan ? 1.05 : 1.48;
    std::uniform_real_distribution<double> angle(0.0, max_angle);
    std::uniform_real_distribution<double> azimuth(-kPi, kPi);
    for (int i = 0; i < 2000; ++i) {
      const double theta = angle(rng);
      const double phi = azimuth(rng);
      const Eigen::Vector3d direction(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                      std::cos(theta));
      Eigen::Vector2d uv;
      ASSERT_TRUE(camera->Project(2.5 * direction, &uv));
      Eigen::Vector3d bearing;
      ASSERT_TRUE(camera->Unproject(uv, &bearing)) << uv.transpose();
      EXPECT_LT(AngleBetween(bearing, direction), 1e-12) << ToString(camera->type()) << " theta " << theta;
    }
  }
}

TEST(CameraTest, JacobiansMatchNumericDifferentiation) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(0.5, 8.0);
  for (const auto& camera : {EurocCam0(), Fisheye()}) {
    for (int i = 0; i < 300; ++i) {
      Eigen::Vector3d p_c;
      const double z = depth(rng);
      if (i < 5) {
        p_c = Eigen::Vector3d(1e-9 * i, -2e-9 * i, z);  // on and next to the optical axis
      } else {
        const double y = 0.6 * z * unit(rng);  // drawn before x: see test/draw.h
        p_c = Eigen::Vector3d(0.9 * z * unit(rng), y, z);
      }
      Eigen::Vector2d uv;
      CameraModel::Jacobian2x3 d_point;
      CameraModel::Jacobian2xN d_params;
      ASSERT_TRUE(camera->Project(p_c, &uv, &d_point, &d_params));
      Eigen::Vector2d uv_plain;
      ASSERT_TRUE(camera->Project(p_c, &uv_plain));
      EXPECT_EQ(uv, uv_plain);

      const auto project_point = [&](const Eigen::VectorXd& p) -> Eigen::VectorXd {
        Eigen::Vector2d out;
        CHECK(camera->Project(p, &out));
        return out;
      };
      const Eigen::MatrixXd numeric_point = test::NumericJacobian(project_point, p_c, 1e-6 * z);
      EXPECT_LE((d_point - numeric_point).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + numeric_point.cwiseAbs().maxCoeff()))
          << ToString(camera->type()) << " at " << p_c.transpose() << "\nanalytic\n"
          << d_point << "\nnumeric\n"
          << numeric_point;

      const std::unique_ptr<CameraModel> copy = camera->Clone();
      const auto project_params = [&](const Eigen::VectorXd& params) -> Eigen::VectorXd {
        copy->set_params(params);
        Eigen::Vector2d out;
        CHECK(copy->Project(p_c, &out));
        return out;
      };
      ASSERT_EQ(d_params.rows(), 2);
      ASSERT_EQ(d_params.cols(), 8);
      const Eigen::MatrixXd numeric_params = test::NumericJacobian(project_params, camera->params(), 1e-7);
      EXPECT_LE((d_params - numeric_params).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + numeric_params.cwiseAbs().maxCoeff()))
          << ToString(camera->type()) << " at " << p_c.transpose() << "\nanalytic\n"
          << d_params << "\nnumeric\n"
          << numeric_params;
    }
  }
}

TEST(CameraTest, PointsBehindTheCameraDoNotProject) {
  for (const auto& camera : {EurocCam0(), Fisheye()}) {
    Eigen::Vector2d uv(-1.0, -1.0);
    EXPECT_FALSE(camera->Project(Eigen::Vector3d(0.1, 0.2, -1.0), &uv));
    EXPECT_FALSE(camera->Project(Eigen::Vector3d(0.1, 0.2, 0.0), &uv));
    EXPECT_FALSE(camera->Project(Eigen::Vector3d(0.0, 0.0, std::numeric_limits<double>::quiet_NaN()), &uv));
    EXPECT_EQ(uv, Eigen::Vector2d(-1.0, -1.0));  // untouched on failure
  }
}

TEST(PinholeRadtanTest, RejectsPointsAndPixelsBeyondTheMonotonicRadius) {
  // radial' = 1 + 3 k1 r^2 vanishes at r^2 = 2/3; the distorted radius peaks there at 0.544.
  Eigen::VectorXd params(8);
  params << 400.0, 400.0, 320.0, 240.0, -0.5, 0.0, 0.0, 0.0;
  const auto camera = MakeCamera(CameraModelType::kPinholeRadtan, 640, 480, params);
  const double max_r = std::sqrt(2.0 / 3.0);
  const double max_rd = max_r * (1.0 - 0.5 * max_r * max_r);
  Eigen::Vector2d uv;
  EXPECT_TRUE(camera->Project(Eigen::Vector3d(0.99 * max_r, 0.0, 1.0), &uv));
  EXPECT_FALSE(camera->Project(Eigen::Vector3d(1.01 * max_r, 0.0, 1.0), &uv));
  Eigen::Vector3d bearing;
  EXPECT_TRUE(camera->Unproject(Eigen::Vector2d(320.0 + 400.0 * 0.99 * max_rd, 240.0), &bearing));
  EXPECT_FALSE(camera->Unproject(Eigen::Vector2d(320.0 + 400.0 * 1.01 * max_rd, 240.0), &bearing));
  EXPECT_FALSE(camera->Unproject(Eigen::Vector2d(320.0, 240.0 + 400.0 * 1.01 * max_rd), &bearing));
}

TEST(KannalaBrandtTest, RejectsPointsAndPixelsBeyondTheMonotonicAngle) {
  // theta_d' = 1 - 0.9 theta^2 vanishes at theta = 1/sqrt(0.9).
  Eigen::VectorXd params(8);
  params << 200.0, 200.0, 256.0, 256.0, -0.3, 0.0, 0.0, 0.0;
  const auto camera = MakeCamera(CameraModelType::kKannalaBrandt, 512, 512, params);
  const double max_theta = 1.0 / std::sqrt(0.9);
  const double max_theta_d = max_theta * (1.0 - 0.3 * max_theta * max_theta);
  Eigen::Vector2d uv;
  EXPECT_TRUE(camera->Project(Eigen::Vector3d(std::tan(0.99 * max_theta), 0.0, 1.0), &uv));
  EXPECT_FALSE(camera->Project(Eigen::Vector3d(std::tan(1.01 * max_theta), 0.0, 1.0), &uv));
  Eigen::Vector3d bearing;
  ASSERT_TRUE(camera->Unproject(Eigen::Vector2d(256.0 + 200.0 * 0.99 * max_theta_d, 256.0), &bearing));
  EXPECT_LT(std::acos(bearing.z()), max_theta);
  EXPECT_FALSE(camera->Unproject(Eigen::Vector2d(256.0 + 200.0 * 1.001 * max_theta_d, 256.0), &bearing));
}

TEST(CameraTest, SetParamsAndCloneKeepModelsIndependent) {
  const auto camera = EurocCam0();
  const std::unique_ptr<CameraModel> copy = camera->Clone();
  EXPECT_EQ(copy->type(), camera->type());
  EXPECT_EQ(copy->params(), camera->params());
  Eigen::VectorXd params = EurocCam0Params();
  params[0] *= 1.1;
  params[4] = -0.5;  // also shrinks the monotonic radius to sqrt(2/3)
  params[5] = 0.0;
  copy->set_params(params);
  EXPECT_EQ(copy->params(), params);
  EXPECT_EQ(camera->params(), EurocCam0Params());
  Eigen::Vector2d uv;
  EXPECT_TRUE(camera->Project(Eigen::Vector3d(0.9, 0.0, 1.0), &uv));
  EXPECT_FALSE(copy->Project(Eigen::Vector3d(0.9, 0.0, 1.0), &uv));
}

TEST(CameraDeathTest, SetParamsWithAnotherSizeIsABrokenInvariant) {
  // gtest's default "fast" style (fork, no re-exec; this program starts no thread): "threadsafe"
  // re-executes the binary, which qemu-user cannot do for an aarch64 one without binfmt_misc.
  const auto camera = Fisheye();
  EXPECT_DEATH(camera->set_params(Eigen::VectorXd::Ones(4)), "parameter count");
}

TEST(CameraTest, PixelToNormalizedMatchesTheBearing) {
  for (const auto& camera : {EurocCam0(), Fisheye()}) {
    Eigen::Vector2d xy;
    ASSERT_TRUE(camera->PixelToNormalized(camera->params().segment<2>(2), &xy));
    EXPECT_LT(xy.norm(), 1e-15);
    const Eigen::Vector3d p_c(0.3, -0.2, 1.1);
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera->Project(p_c, &uv));
    ASSERT_TRUE(camera->PixelToNormalized(uv, &xy));
    EXPECT_LT((xy - p_c.head<2>() / p_c.z()).norm(), 1e-12);
  }
}

TEST(CameraTest, InImageHonoursTheBorder) {
  const auto camera = EurocCam0();
  EXPECT_TRUE(camera->InImage(Eigen::Vector2d(0.0, 0.0)));
  EXPECT_TRUE(camera->InImage(Eigen::Vector2d(751.0, 479.0)));
  EXPECT_FALSE(camera->InImage(Eigen::Vector2d(751.5, 10.0)));
  EXPECT_FALSE(camera->InImage(Eigen::Vector2d(5.0, 5.0), 10.0));
}

}  // namespace
}  // namespace vio
