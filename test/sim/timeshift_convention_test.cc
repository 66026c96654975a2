// The td sign convention, end to end: a simulated sequence shifted by vio_timeshift's library call
// must still re-render at t_cam + td when td is the one ReadSequenceTruth reports (td - shift).

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_util.h"
#include "vio/io/euroc.h"
#include "vio/io/timeshift.h"
#include "vio/sim/output.h"
#include "vio/sim/render.h"
#include "vio/sim/simulator.h"

namespace vio::sim {
namespace {

constexpr double kTrueTd = 0.0371;
constexpr double kShiftMs = 30.0;

Scenario OneSmallCamera() {
  Scenario s;
  s.trajectory.type = TrajectoryType::kRichRotation;
  s.trajectory.rich_rotation.duration_s = 1.2;
  s.seed = 4;
  SimCamera c;
  c.calibration.name = "cam0";
  c.calibration.width = 96;
  c.calibration.height = 64;
  c.calibration.params.resize(8);
  c.calibration.params << 60.0, 61.0, 47.5, 31.2, -0.2, 0.05, 0.001, -0.0005;
  c.calibration.td = kTrueTd;
  c.calibration.T_b_c = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(-1.4, Eigen::Vector3d(0.2, 1.0, 0.1).normalized())),
                             Eigen::Vector3d(0.05, -0.02, 0.01));
  s.cameras.push_back(c);
  return s;
}

/// Mean absolute grey difference between each image of `root` and a noise-free rendering at
/// IMU time t_cam + td.
double MeanRenderDifference(const std::string& root, const SimulatedSequence& sequence, double td) {
  const io::EurocDataset dataset = io::EurocDataset::Open(root).value();
  const CameraCalibration& camera = sequence.truth.cameras[0];
  const Renderer renderer = Renderer::Create(camera).value();
  double sum = 0.0;
  int count = 0;
  for (size_t k = 0; k < dataset.images(0).size(); k += 3) {
    const io::ImageRecord& record = dataset.images(0)[k];
    const double t_exposure = NsToSeconds(record.t_ns - sequence.time_origin_ns) + td;
    cv::Mat expected, diff;
    renderer.Render(*sequence.scene, sequence.trajectory->T_w_b(t_exposure) * camera.T_b_c, &expected);
    cv::absdiff(cv::imread(record.path, cv::IMREAD_UNCHANGED), expected, diff);
    sum += cv::mean(diff)[0];
    ++count;
  }
  EXPECT_GT(count, 3);
  return sum / count;
}

TEST(TimeShiftConventionTest, ShiftingStampsByPlusXChangesTrueTdByMinusX) {
  const std::string dir = test::MakeTempDir("timeshift_convention");
  const SimulatedSequence sequence = SimulateFeatures(OneSmallCamera()).value();
  ASSERT_TRUE(WriteSequence(dir + "/original", sequence, WriteOptions()).ok());
  ASSERT_TRUE(io::ShiftCameraStamps(dir + "/original", dir + "/plus", kShiftMs).ok());
  ASSERT_TRUE(io::ShiftCameraStamps(dir + "/plus/mav0", dir + "/back", -kShiftMs).ok());

  const double td_original = ReadSequenceTruth(dir + "/original")->rig.cameras[0].td;
  const double td_plus = ReadSequenceTruth(dir + "/plus")->rig.cameras[0].td;
  const double td_back = ReadSequenceTruth(dir + "/back")->rig.cameras[0].td;
  EXPECT_NEAR(td_original, kTrueTd, 1e-9);
  EXPECT_NEAR(td_plus, kTrueTd - kShiftMs * 1e-3, 1e-9);
  EXPECT_NEAR(td_back, kTrueTd, 1e-9);

  // The shifted images are the same pictures under later stamps: only td - shift explains them.
  const double right = MeanRenderDifference(dir + "/plus", sequence, td_plus);
  const double wrong_sign = MeanRenderDifference(dir + "/plus", sequence, kTrueTd + kShiftMs * 1e-3);
  const double unshifted = MeanRenderDifference(dir + "/plus", sequence, kTrueTd);
  EXPECT_LT(right, 0.5);
  EXPECT_GT(wrong_sign, right + 2.0);
  EXPECT_GT(unshifted, right + 2.0);
  EXPECT_LT(MeanRenderDifference(dir + "/back", sequence, td_back), 0.5);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vio::sim
