// configs/sim/euroc_room_two_cam.yaml rendered into an EuRoC ASL folder plays through
// vio::io::DatasetPlayer with both cameras interleaved in time, each at its own stamps, with
// each camera's sensor.yaml giving its calibration and truth.yaml its own td.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vio/io/dataset_player.h"
#include "vio/io/euroc.h"
#include "vio/sim/output.h"
#include "vio/sim/scenario_yaml.h"
#include "vio/sim/simulator.h"

namespace vio::sim {
namespace {

class CameraLog : public io::PlaybackConsumer {
 public:
  Status AddImu(const ImuSample&) override { return Status::Ok(); }
  Status AddImage(int camera, double t_cam, const cv::Mat& image) override {
    cameras.push_back(camera);
    stamps.push_back(t_cam);
    EXPECT_EQ(image.type(), CV_8UC1);
    return Status::Ok();
  }
  std::vector<int> cameras;
  std::vector<double> stamps;
};

TEST(SimTwoCamera, RenderedFolderPlaysBothCamerasInterleaved) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  StatusOr<Scenario> scenario = LoadScenario(std::string(VIO_CONFIGS_DIR) + "/sim/euroc_room_two_cam.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().message();
  ASSERT_EQ(scenario->cameras.size(), 2u);
  scenario->trajectory.spline.duration_s = 1.5;  // a few frames suffice
  const StatusOr<SimulatedSequence> sequence = SimulateFeatures(*scenario);
  ASSERT_TRUE(sequence.ok()) << sequence.status().message();
  const std::string out = test::MakeTempDir("sim_two_camera_player");
  WriteOptions write;
  write.render = scenario->render;
  ASSERT_TRUE(WriteSequence(out, *sequence, write).ok());

  io::EurocOpenOptions open;
  open.cameras = {0, 1};
  const StatusOr<io::EurocDataset> dataset = io::EurocDataset::Open(out, open);
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  // Each camera's sensor.yaml gives its own calibration; truth.yaml its own td.
  for (int k : {0, 1}) {
    const CameraCalibration& read = dataset->calibration().cameras[k];
    const CameraCalibration& truth = sequence->truth.cameras[k];
    EXPECT_EQ(read.name, truth.name);
    EXPECT_TRUE(read.params.isApprox(truth.params, 1e-9)) << k;
    EXPECT_LT((read.T_b_c.p() - truth.T_b_c.p()).norm(), 1e-9) << k;
  }
  const StatusOr<SimTruth> truth = ReadSequenceTruth(out);
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  ASSERT_EQ(truth->rig.cameras.size(), 2u);
  EXPECT_NEAR(truth->rig.cameras[1].td - truth->rig.cameras[0].td, 0.005, 1e-12);

  io::DatasetPlayerOptions play;
  play.time_shift_s = 0.01;
  const StatusOr<io::DatasetPlayer> player = io::DatasetPlayer::Create(*dataset, play);
  ASSERT_TRUE(player.ok()) << player.status().message();
  CameraLog log;
  const StatusOr<io::PlaybackStats> stats = player->Play(&log);
  ASSERT_TRUE(stats.ok()) << stats.status().message();
  ASSERT_GE(log.stamps.size(), 20u);
  EXPECT_EQ(log.stamps.size(), dataset->images(0).size() + dataset->images(1).size());
  EXPECT_EQ(log.cameras.front(), 0);
  EXPECT_NEAR(log.stamps.front(), player->Seconds(dataset->images(0).front().t_ns) + 0.01, 1e-9);
  // cam0, cam1, cam0, ...: camera 1 exposed 25 ms after camera 0 at 20 Hz.
  for (size_t i = 1; i < log.stamps.size(); ++i) {
    EXPECT_NE(log.cameras[i], log.cameras[i - 1]) << i;
    EXPECT_NEAR(log.stamps[i] - log.stamps[i - 1], 0.025, 1e-6) << i;
  }
}

}  // namespace
}  // namespace vio::sim
