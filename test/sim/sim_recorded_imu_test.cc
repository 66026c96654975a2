// Hybrid sequences (SimulateHybrid, vio_sim --imu_from): the real EuRoC V1_02 (and V1_01) IMU paired
// with images rendered along its groundtruth fused with it. The rendered camera motion must agree
// with the given gyro and accelerometer on the IMU's clock, pass through the groundtruth, the true td
// must be the commanded one, and an IMU that does not belong to the groundtruth or does not cover the
// span must give a clear error.

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vio/core/so3.h"
#include "vio/core/stats.h"
#include "vio/io/euroc.h"
#include "vio/sim/recorded_imu.h"
#include "vio/sim/simulator.h"

namespace vio::sim {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kTd = 0.02;  // commanded td, s

std::string V102Dir() { return test::SharedDataDir() + "/kimera_online_alignment/mav0"; }
std::string V102Imu() { return V102Dir() + "/imu0/data.csv"; }

Scenario V102Scenario(double duration_s) {
  Scenario s = EurocRoomScenario(V102Dir() + "/gt0/data.csv", kTd, 3);
  s.trajectory.spline.duration_s = duration_s;
  return s;
}

HybridImuOptions ImuFrom(const std::string& path) {
  HybridImuOptions o;
  o.imu_path = path;
  return o;
}

/// Gyro integrated between two IMU-clock instants (absolute ns), linear between samples, less the
/// biases written in the sequence's groundtruth rows (which share the IMU samples' stamps).
Eigen::Quaterniond IntegrateGyro(const SimulatedSequence& seq, TimestampNs from_ns, TimestampNs to_ns) {
  auto gyro_at = [&seq](TimestampNs t_ns) {
    const auto after = std::lower_bound(seq.imu.begin() + 1, seq.imu.end() - 1, t_ns,
                                        [](const io::ImuRecord& r, TimestampNs t) { return r.t_ns < t; });
    const size_t k = static_cast<size_t>(after - seq.imu.begin());
    const io::ImuRecord &a = seq.imu[k - 1], &b = seq.imu[k];
    const double alpha = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    return Eigen::Vector3d((1.0 - alpha) * a.gyro + alpha * b.gyro - seq.groundtruth[k].bg);
  };
  constexpr TimestampNs kStepNs = 1'000'000;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (TimestampNs t = from_ns; t < to_ns; t += kStepNs) {
    const TimestampNs t1 = std::min(t + kStepNs, to_ns);
    q = q * so3::ExpQuaternion(gyro_at(t + (t1 - t) / 2) * NsToSeconds(t1 - t));
  }
  return q;
}

TEST(SimRecordedImuTest, RenderedCameraMotionAgreesWithTheRealGyro) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  HybridReport report;
  // The whole IMU span: the clock offset is measured from the angular accelerations, and a 12 s
  // piece gives 2.3 ms where the whole 39 s give 1.0 ms.
  const StatusOr<SimulatedSequence> seq = SimulateHybrid(V102Scenario(38.9), ImuFrom(V102Imu()), &report);
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_TRUE(report.fused);
  EXPECT_NEAR(report.knot_spacing_s, 0.005, 1e-6);  // the IMU's interval (gt0 is at 40 Hz)
  // The issue measured the groundtruth's stamps about 1.0 ms late against the gyro.
  EXPECT_GT(report.groundtruth_delay_s, 0.5e-3);
  EXPECT_LT(report.groundtruth_delay_s, 1.5e-3);
  EXPECT_LT(report.agreement.median_deg, 0.1);
  EXPECT_GT(report.agreement.windows, 150);

  // The samples are the file's, unchanged, and the truth's biases are the groundtruth's.
  const std::vector<io::ImuRecord> real = io::ReadImuCsv(V102Imu()).value();
  size_t first = 0;
  while (real[first].t_ns < seq->imu.front().t_ns) ++first;
  ASSERT_EQ(real[first].t_ns, seq->imu.front().t_ns);
  EXPECT_EQ(real[first + 100].gyro, seq->imu[100].gyro);
  EXPECT_EQ(real[first + 100].accel, seq->imu[100].accel);
  EXPECT_NEAR(seq->bg0.z(), 0.075806, 1e-5);  // gt0's b_w z, constant over its first rows
  EXPECT_NEAR(seq->ba0.y(), 0.103464, 1e-5);
  EXPECT_EQ(seq->truth.cameras.at(0).td, kTd);

  // What is rendered: body rotation between exposures 0.2 s apart, from the camera poses, against
  // the gyro integrated between the IMU-clock exposure instants stamp + td.
  const Eigen::Quaterniond q_b_c = seq->truth.cameras[0].T_b_c.q();
  const std::vector<const FeatureFrame*> frames = seq->CameraFrames(0);
  std::vector<double> errors_deg, errors_td_off_deg;
  for (size_t k = 0; k + 4 < frames.size(); k += 4) {
    const Eigen::Quaterniond q_w_b0 = frames[k]->T_w_c.q() * q_b_c.conjugate();
    const Eigen::Quaterniond q_w_b1 = frames[k + 4]->T_w_c.q() * q_b_c.conjugate();
    const TimestampNs t0 = seq->ToNs(frames[k]->t_exposure), t1 = seq->ToNs(frames[k + 4]->t_exposure);
    const Eigen::Quaterniond rendered = q_w_b0.conjugate() * q_w_b1;
    errors_deg.push_back(so3::Log(rendered.conjugate() * IntegrateGyro(*seq, t0, t1)).norm() * kRadToDeg);
    // The same with the exposures read 10 ms off: must be clearly worse, or the check sees no td.
    constexpr TimestampNs kOffNs = 10'000'000;
    errors_td_off_deg.push_back(so3::Log(rendered.conjugate() * IntegrateGyro(*seq, t0 + kOffNs, t1 + kOffNs)).norm() *
                                kRadToDeg);
  }
  ASSERT_GT(errors_deg.size(), 150u);
  EXPECT_LT(Median(errors_deg), 0.1);
  EXPECT_GT(Median(errors_td_off_deg), 2.0 * Median(errors_deg));
}

TEST(SimRecordedImuTest, DenseKnotsAreWhatMakesTheGroundtruthAgree) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  HybridReport dense;
  HybridImuOptions groundtruth_only = ImuFrom(V102Imu());
  groundtruth_only.fuse_imu = false;
  ASSERT_TRUE(SimulateHybrid(V102Scenario(12.0), groundtruth_only, &dense).ok());
  EXPECT_NEAR(dense.knot_spacing_s, 0.025, 1e-6);  // gt0 is at 40 Hz
  // The default 0.1 s knots on the same groundtruth and IMU, with the measured clock offset.
  SplineFitOptions sparse;
  sparse.duration_s = 12.0;
  TimestampNs origin_ns = 0;
  const auto trajectory = LoadSplineTrajectory(V102Dir() + "/gt0/data.csv", sparse, &origin_ns).value();
  RecordedImu imu;
  imu.records = io::ReadImuCsv(V102Imu()).value();
  imu.biases = io::ReadGroundTruthCsv(V102Dir() + "/gt0/data.csv").value();
  const GyroAgreement coarse =
      MeasureGyroAgreement(*trajectory, origin_ns - SecondsToNs(dense.groundtruth_delay_s), imu, 0.2);
  EXPECT_GT(coarse.median_deg, 1.5 * dense.agreement.median_deg);
}

TEST(SimRecordedImuTest, FusedMotionAgreesWithTheRealAccelerometer) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  HybridReport fused, groundtruth;
  ASSERT_TRUE(SimulateHybrid(V102Scenario(12.0), ImuFrom(V102Imu()), &fused).ok());
  HybridImuOptions groundtruth_only = ImuFrom(V102Imu());
  groundtruth_only.fuse_imu = false;
  ASSERT_TRUE(SimulateHybrid(V102Scenario(12.0), groundtruth_only, &groundtruth).ok());
  // Velocity change over 20 ms against the integrated accelerometer: 1.2 against 5.1 mm/s here.
  EXPECT_GT(fused.accel_agreement.windows, 500);
  EXPECT_LT(fused.accel_agreement.median_m_s, 0.5 * groundtruth.accel_agreement.median_m_s);
  EXPECT_LT(fused.agreement.median_deg, groundtruth.agreement.median_deg);
}

// EuRoC's IMU steps have a median of 4.99994 ms against a mean of 5 ms: knots at the median would drift
// 1.7 ms from the samples over V1_01 and render the rotation about 1 ms early on average.
TEST(SimRecordedImuTest, FusedMotionStaysOnTheImuClockAndOnTheGroundtruth) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  const std::string dir = test::SharedDataDir() + "/euroc_micro/mav0";
  Scenario scenario = EurocRoomScenario(dir + "/state_groundtruth_estimate0/data.csv", 0.0, 1);
  scenario.features.landmarks_per_m2 = 5.0;  // only the motion is checked
  HybridReport report;
  const StatusOr<SimulatedSequence> seq = SimulateHybrid(scenario, ImuFrom(dir + "/imu0/data.csv"), &report);
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  RecordedImu imu;
  imu.records = io::ReadImuCsv(dir + "/imu0/data.csv").value();
  imu.biases = io::ReadGroundTruthCsv(dir + "/state_groundtruth_estimate0/data.csv").value();
  const StatusOr<double> offset = EstimateGroundtruthDelay(*seq->trajectory, seq->time_origin_ns, imu, 0.2, 0.02);
  ASSERT_TRUE(offset.ok()) << offset.status().message();
  EXPECT_LT(std::abs(*offset), 0.2e-3);

  // Through every groundtruth position (moved onto the IMU clock) away from the ends.
  const io::Trajectory groundtruth = io::ReadTrajectory(dir + "/state_groundtruth_estimate0/data.csv").value();
  double worst_m = 0.0;
  int checked = 0;
  for (const io::StampedPose& p : groundtruth) {
    const double t = NsToSeconds(p.t_ns - SecondsToNs(report.groundtruth_delay_s) - seq->time_origin_ns);
    if (t < seq->trajectory->t_begin() + 0.5 || t > seq->trajectory->t_end() - 0.5) continue;
    worst_m = std::max(worst_m, (seq->trajectory->T_w_b(t).p() - p.T_w_b.p()).norm());
    ++checked;
  }
  EXPECT_GT(checked, 2500);
  EXPECT_LT(worst_m, 1e-3);
}

TEST(SimRecordedImuTest, ShortOrForeignImuIsAClearError) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  const std::string dir = test::MakeTempDir("recorded_imu");
  std::vector<io::ImuRecord> real = io::ReadImuCsv(V102Imu()).value();

  // Ends 5 s into a 12 s span.
  std::vector<io::ImuRecord> short_imu(real.begin(), real.begin() + std::ptrdiff_t{200} * 7);
  ASSERT_TRUE(io::WriteImuCsv(dir + "/short.csv", short_imu).ok());
  const StatusOr<SimulatedSequence> too_short =
      SimulateHybrid(V102Scenario(12.0), ImuFrom(dir + "/short.csv"), nullptr);
  ASSERT_FALSE(too_short.ok());
  EXPECT_NE(too_short.status().message().find("covers"), std::string::npos) << too_short.status().message();
  EXPECT_NE(too_short.status().message().find("short.csv"), std::string::npos) << too_short.status().message();

  // The same IMU with its stamps 0.5 s late: it overlaps the groundtruth but is not its motion.
  std::vector<io::ImuRecord> shifted = real;
  for (io::ImuRecord& r : shifted) r.t_ns += 500'000'000;
  ASSERT_TRUE(io::WriteImuCsv(dir + "/shifted.csv", shifted).ok());
  const StatusOr<SimulatedSequence> foreign =
      SimulateHybrid(V102Scenario(12.0), ImuFrom(dir + "/shifted.csv"), nullptr);
  ASSERT_FALSE(foreign.ok());
  EXPECT_NE(foreign.status().message().find("recorded along this groundtruth"), std::string::npos)
      << foreign.status().message();

  // Another sequence's IMU (V1_01) does not overlap V1_02's groundtruth at all.
  const StatusOr<SimulatedSequence> other =
      SimulateHybrid(V102Scenario(12.0), ImuFrom(test::SharedDataDir() + "/euroc_micro/mav0/imu0/data.csv"), nullptr);
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.status().message().find("overlap"), std::string::npos) << other.status().message();

  // A parametric motion has no recorded IMU.
  const StatusOr<SimulatedSequence> circle = SimulateHybrid(HuangCircleScenario(0.0, 1), ImuFrom(V102Imu()), nullptr);
  ASSERT_FALSE(circle.ok());
  EXPECT_NE(circle.status().message().find("groundtruth"), std::string::npos);
}

}  // namespace
}  // namespace vio::sim
