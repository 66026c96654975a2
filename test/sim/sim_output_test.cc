// Written sequences: EuRoC layout read back through vio::io, truth file, features, time offsets.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_util.h"
#include "vio/io/csv.h"
#include "vio/io/euroc.h"
#include "vio/sim/output.h"
#include "vio/sim/simulator.h"

namespace vio::sim {
namespace {

/// 1.5 s, two small asynchronous cameras with different time offsets.
Scenario TinyScenario() {
  Scenario s;
  s.trajectory.type = TrajectoryType::kRichRotation;
  s.trajectory.rich_rotation.duration_s = 1.5;
  s.seed = 9;
  for (int i = 0; i < 2; ++i) {
    SimCamera c;
    c.calibration.name = "cam" + std::to_string(i);
    c.calibration.width = 96;
    c.calibration.height = 64;
    c.calibration.params.resize(8);
    c.calibration.params << 60.0, 61.0, 47.5, 31.2, -0.2, 0.05, 0.001, -0.0005;
    c.calibration.rate_hz = i == 0 ? 20.0 : 10.0;
    c.calibration.td = i == 0 ? 0.0371 : -0.0154;
    c.phase_s = i == 0 ? 0.0 : 0.013;
    c.calibration.T_b_c =
        Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i - 1.5, Eigen::Vector3d(0.2, 1.0, 0.1).normalized())),
             Eigen::Vector3d(0.05, -0.02 * i, 0.01));
    s.cameras.push_back(c);
  }
  s.render.pixel_noise_sigma = 2.0;
  return s;
}

class SimOutputTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::MakeTempDir("sim_output"));
    scenario_ = new Scenario(TinyScenario());
    sequence_ = new SimulatedSequence(SimulateFeatures(*scenario_).value());
    WriteOptions options;
    options.render = scenario_->render;
    const Status status = WriteSequence(*dir_, *sequence_, options);
    ASSERT_TRUE(status.ok()) << status.message();
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete sequence_;
    delete scenario_;
    delete dir_;
  }
  static std::string* dir_;
  static Scenario* scenario_;
  static SimulatedSequence* sequence_;
};
std::string* SimOutputTest::dir_ = nullptr;
Scenario* SimOutputTest::scenario_ = nullptr;
SimulatedSequence* SimOutputTest::sequence_ = nullptr;

TEST_F(SimOutputTest, ReadsBackThroughTheEurocReader) {
  const auto dataset = io::EurocDataset::Open(*dir_);
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  EXPECT_EQ(dataset->report().rows_skipped, 0);
  ASSERT_EQ(dataset->num_cameras(), 2);
  ASSERT_EQ(dataset->imu().size(), sequence_->imu.size());
  for (size_t k = 0; k < sequence_->imu.size(); k += 37) {
    EXPECT_EQ(dataset->imu()[k].t_ns, sequence_->imu[k].t_ns);
    EXPECT_LT((dataset->imu()[k].gyro - sequence_->imu[k].gyro).norm(), 1e-12);
    EXPECT_LT((dataset->imu()[k].accel - sequence_->imu[k].accel).norm(), 1e-12);
  }
  ASSERT_EQ(dataset->groundtruth().size(), sequence_->groundtruth.size());
  const io::GroundTruthRecord& gt = dataset->groundtruth()[50];
  EXPECT_TRUE(gt.has_velocity_and_biases);
  EXPECT_LT((gt.p_w_b - sequence_->groundtruth[50].p_w_b).norm(), 1e-12);
  EXPECT_LT((gt.bg - sequence_->groundtruth[50].bg).norm(), 1e-12);
  for (int c = 0; c < 2; ++c) {
    const std::vector<const FeatureFrame*> frames = sequence_->CameraFrames(c);
    ASSERT_EQ(dataset->images(c).size(), frames.size());
    for (size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(dataset->images(c)[k].t_ns, frames[k]->t_ns);
    const CameraCalibration& read = dataset->calibration().cameras[c];
    EXPECT_LT((read.params - scenario_->cameras[c].calibration.params).norm(), 1e-12);
    EXPECT_LT((read.T_b_c.Matrix() - scenario_->cameras[c].calibration.T_b_c.Matrix()).norm(), 1e-9);
    EXPECT_EQ(read.td, 0.0) << "the true td is only in truth.yaml";
  }
  EXPECT_EQ(dataset->calibration().imu.noise.accel_random_walk, scenario_->imu.noise.accel_random_walk);
}

TEST_F(SimOutputTest, TruthFileRoundTrips) {
  const auto truth = ReadTruth(TruthPath(*dir_));
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  EXPECT_EQ(TruthPath(*dir_ + "/mav0"), TruthPath(*dir_));
  ASSERT_EQ(truth->rig.cameras.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    const CameraCalibration& expected = scenario_->cameras[c].calibration;
    const CameraCalibration& read = truth->rig.cameras[c];
    EXPECT_EQ(read.td, expected.td);
    EXPECT_EQ(read.params, expected.params);
    EXPECT_EQ(read.width, expected.width);
    EXPECT_EQ(read.rate_hz, expected.rate_hz);
    EXPECT_LT((read.T_b_c.Matrix() - expected.T_b_c.Matrix()).norm(), 1e-15);
  }
  EXPECT_EQ(truth->bg0, scenario_->imu.bg0);
  EXPECT_EQ(truth->time_origin_ns, sequence_->time_origin_ns);
  EXPECT_EQ(truth->seed, 9u);
  EXPECT_EQ(truth->scale, 1.0);
  EXPECT_EQ(truth->gravity_w, GravityWorld());
}

TEST_F(SimOutputTest, ImagesAreRenderedAtStampPlusTd) {
  const auto truth = ReadTruth(TruthPath(*dir_)).value();
  const auto dataset = io::EurocDataset::Open(*dir_).value();
  // Noise-free re-rendering at T_w_b(t_cam + td) T_b_c, from the written stamp and truth alone.
  const Scene& scene = *sequence_->scene;
  for (int c = 0; c < 2; ++c) {
    const Renderer renderer = Renderer::Create(truth.rig.cameras[c]).value();
    for (size_t k = 0; k < dataset.images(c).size(); k += 4) {
      const io::ImageRecord& record = dataset.images(c)[k];
      const double t_exposure = NsToSeconds(record.t_ns - truth.time_origin_ns) + truth.rig.cameras[c].td;
      cv::Mat expected, expected_shifted;
      renderer.Render(scene, sequence_->trajectory->T_w_b(t_exposure) * truth.rig.cameras[c].T_b_c, &expected);
      // The same image 20 ms off: a wrong td would match this one instead.
      renderer.Render(scene, sequence_->trajectory->T_w_b(t_exposure + 0.02) * truth.rig.cameras[c].T_b_c,
                      &expected_shifted);
      const cv::Mat written = cv::imread(record.path, cv::IMREAD_UNCHANGED);
      ASSERT_EQ(written.type(), CV_8UC1) << record.path;
      cv::Mat diff, diff_shifted;
      cv::absdiff(written, expected, diff);
      cv::absdiff(written, expected_shifted, diff_shifted);
      // Pixel noise sigma 2: mean |noise| ~ 1.6 grey levels.
      EXPECT_LT(cv::mean(diff)[0], 2.0) << record.path;
      EXPECT_GT(cv::mean(diff_shifted)[0], cv::mean(diff)[0] + 2.0) << record.path;
    }
  }
}

TEST_F(SimOutputTest, FeaturesCsvListsEveryObservation) {
  auto csv = io::CsvFile::Open(*dir_ + "/mav0/features.csv");
  ASSERT_TRUE(csv.ok()) << csv.status().message();
  size_t expected = 0;
  for (const FeatureFrame& f : sequence_->frames) expected += f.obs.size();
  io::CsvRow row;
  size_t rows = 0;
  const FeatureFrame& first = sequence_->frames.front();
  while (csv->Next(&row)) {
    ASSERT_EQ(row.fields.size(), 7u);
    if (rows == 0) {
      int64_t t_ns = 0, id = 0;
      double u = 0;
      ASSERT_TRUE(io::ParseInt64(row.fields[0], &t_ns));
      ASSERT_TRUE(io::ParseInt64(row.fields[2], &id));
      ASSERT_TRUE(io::ParseDouble(row.fields[5], &u));
      EXPECT_EQ(t_ns, first.t_ns);
      EXPECT_EQ(id, first.obs[0].landmark_id);
      EXPECT_EQ(u, first.obs[0].uv_noisy.x());
    }
    ++rows;
  }
  EXPECT_EQ(rows, expected);
  EXPECT_TRUE(std::filesystem::exists(*dir_ + "/mav0/landmarks.csv"));
}

TEST(SimOutputFeaturesOnlyTest, WritesNoCameraFolders) {
  const std::string dir = test::MakeTempDir("sim_features_only");
  const SimulatedSequence seq = SimulateFeatures(TinyScenario()).value();
  WriteOptions options;
  options.images = false;
  ASSERT_TRUE(WriteSequence(dir, seq, options).ok());
  EXPECT_FALSE(std::filesystem::exists(dir + "/mav0/cam0"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/mav0/features.csv"));
  EXPECT_TRUE(ReadTruth(TruthPath(dir)).ok());
  EXPECT_TRUE(io::ReadImuCsv(dir + "/mav0/imu0/data.csv").ok());
  std::filesystem::remove_all(dir);
}

TEST(SimOutputTruthTest, BadTruthFileNamesFileAndKey) {
  const std::string dir = test::MakeTempDir("sim_bad_truth");
  const std::string path = dir + "/truth.yaml";
  std::ofstream(path) << "scale: 1\ntime_origin_ns: 12x\nseed: 1\n";
  const auto truth = ReadTruth(path);
  ASSERT_FALSE(truth.ok());
  EXPECT_NE(truth.status().message().find(path + ":2"), std::string::npos) << truth.status().message();
  EXPECT_NE(truth.status().message().find("time_origin_ns"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vio::sim
