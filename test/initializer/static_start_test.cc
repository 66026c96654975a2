// Static start on the real EuRoC slice (V1_01, platform still over the 4.7 s of images): the
// initializer must wait for motion, and its static gyro bias and gravity direction are compared
// with the vicon2gt groundtruth.

#include <cmath>
#include <cstdio>
#include <memory>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_util.h"
#include "vio/frontend/feature_tracker.h"
#include "vio/initializer/initializer.h"
#include "vio/io/euroc.h"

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
  sensors.focal_length_px = tracker->focal_length_px();
  sensors.imu_noise = dataset->calibration().imu.noise;
  StatusOr<Initializer> init = Initializer::Create(InitializerOptions(), sensors);
  ASSERT_TRUE(init.ok()) << init.status().message();

  const std::vector<io::ImuRecord>& imu = dataset->imu();
  const std::vector<io::ImageRecord>& images = dataset->images(0);
  size_t next_imu = 0;
  bool static_seen = false;
  for (const io::ImageRecord& image : images) {
    while (next_imu < imu.size() && imu[next_imu].t_ns <= image.t_ns) {
      ImuSample s;
      s.t = NsToSeconds(imu[next_imu].t_ns);
      s.gyro = imu[next_imu].gyro;
      s.accel = imu[next_imu].accel;
      ASSERT_TRUE(init->AddImu(s).ok());
      ++next_imu;
    }
    const cv::Mat gray = cv::imread(image.path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << image.path;
    StatusOr<TrackedFrame> frame = tracker->Process(NsToSeconds(image.t_ns), gray);
    ASSERT_TRUE(frame.ok()) << frame.status().message();
    ASSERT_TRUE(init->AddFrame(*frame).ok());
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
  const double g_err_deg =
      std::atan2(prior.gravity_direction_b.cross(gravity_b_true).norm(), prior.gravity_direction_b.dot(gravity_b_true)) *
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

}  // namespace
}  // namespace vio
