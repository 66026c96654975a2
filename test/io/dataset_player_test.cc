#include "vio/io/dataset_player.h"

#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"

namespace vio::io {
namespace {

/// Records what the player hands over.
class Recorder : public PlaybackConsumer {
 public:
  Status AddImu(const ImuSample& sample) override {
    imu_t.push_back(sample.t);
    return Status::Ok();
  }
  Status AddImage(int camera, double t_cam, const cv::Mat& image) override {
    image_t.push_back(t_cam);
    image_camera.push_back(camera);
    EXPECT_EQ(image.type(), CV_8UC1);
    return refuse_images ? Status::Error("refused") : Status::Ok();
  }
  void AfterMeasurement() override { ++after; }

  std::vector<double> imu_t;
  std::vector<double> image_t;
  std::vector<int> image_camera;
  int after = 0;
  bool refuse_images = false;
};

StatusOr<EurocDataset> Micro(std::vector<int> cameras = {0}) {
  EurocOpenOptions options;
  options.mode = ReadMode::kLenient;
  options.cameras = std::move(cameras);
  return EurocDataset::Open(test::SharedDataDir() + "/euroc_micro", options);
}

TEST(DatasetPlayer, ReplaysImuAndShiftedImagesInTimeOrderFromTheFirstImuStamp) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  const StatusOr<EurocDataset> dataset = Micro();
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  DatasetPlayerOptions options;
  options.time_shift_s = 0.05;
  options.prefetch_images = 2;
  const StatusOr<DatasetPlayer> player = DatasetPlayer::Create(*dataset, options);
  ASSERT_TRUE(player.ok()) << player.status().message();
  EXPECT_EQ(player->origin_ns(), dataset->imu().front().t_ns);
  Recorder recorder;
  const StatusOr<PlaybackStats> stats = player->Play(&recorder);
  ASSERT_TRUE(stats.ok()) << stats.status().message();
  EXPECT_EQ(recorder.imu_t.size(), dataset->imu().size());
  EXPECT_EQ(recorder.imu_t.front(), 0.0);
  EXPECT_EQ(stats->images_read, static_cast<int>(dataset->images(0).size()));
  EXPECT_EQ(static_cast<int>(recorder.image_t.size()), stats->images_read - stats->images_unreadable);
  EXPECT_NEAR(recorder.image_t.front(), player->Seconds(dataset->images(0).front().t_ns) + 0.05, 1e-9);
  EXPECT_EQ(recorder.after, static_cast<int>(recorder.imu_t.size() + recorder.image_t.size()));
  for (size_t i = 1; i < recorder.image_t.size(); ++i) EXPECT_GT(recorder.image_t[i], recorder.image_t[i - 1]);
}

TEST(DatasetPlayer, ReplaysEveryCameraInterleavedInTimeOrderWithTheShift) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  const StatusOr<EurocDataset> dataset = Micro({0, 1});
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  ASSERT_EQ(dataset->num_cameras(), 2);
  DatasetPlayerOptions options;
  options.time_shift_s = -0.02;
  options.prefetch_images = 3;
  const StatusOr<DatasetPlayer> player = DatasetPlayer::Create(*dataset, options);
  ASSERT_TRUE(player.ok()) << player.status().message();
  Recorder recorder;
  const StatusOr<PlaybackStats> stats = player->Play(&recorder);
  ASSERT_TRUE(stats.ok()) << stats.status().message();
  EXPECT_EQ(stats->images_read, static_cast<int>(dataset->images(0).size() + dataset->images(1).size()));
  // Each camera's frames at its own stamps, shifted, in the dataset's order.
  for (int camera : {0, 1}) {
    std::vector<double> expected, got;
    for (const ImageRecord& r : dataset->images(camera)) expected.push_back(player->Seconds(r.t_ns) - 0.02);
    for (size_t i = 0; i < recorder.image_t.size(); ++i) {
      if (recorder.image_camera[i] == camera) got.push_back(recorder.image_t[i]);
    }
    ASSERT_EQ(got.size(), expected.size()) << "camera " << camera;
    for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], expected[i], 1e-9) << camera << " " << i;
  }
  // Interleaved: non-decreasing time over both cameras, camera 0 first on equal stamps.
  for (size_t i = 1; i < recorder.image_t.size(); ++i) {
    EXPECT_GE(recorder.image_t[i], recorder.image_t[i - 1]) << i;
    if (recorder.image_t[i] == recorder.image_t[i - 1])
      EXPECT_GT(recorder.image_camera[i], recorder.image_camera[i - 1]);
  }
}

TEST(DatasetPlayer, StopsAfterMaxSecondsAndCountsRefusals) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  const StatusOr<EurocDataset> dataset = Micro();
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  DatasetPlayerOptions options;
  options.max_seconds = 1.0;
  options.prefetch_images = 0;
  const StatusOr<DatasetPlayer> player = DatasetPlayer::Create(*dataset, options);
  ASSERT_TRUE(player.ok()) << player.status().message();
  Recorder recorder;
  recorder.refuse_images = true;
  const StatusOr<PlaybackStats> stats = player->Play(&recorder);
  ASSERT_TRUE(stats.ok()) << stats.status().message();
  ASSERT_FALSE(recorder.image_t.empty());
  EXPECT_LE(recorder.image_t.back() - recorder.image_t.front(), 1.0);
  EXPECT_LT(recorder.image_t.size(), dataset->images(0).size());
  EXPECT_EQ(stats->frames_refused, static_cast<int>(recorder.image_t.size()));

  options.prefetch_images = -1;
  EXPECT_FALSE(DatasetPlayer::Create(*dataset, options).ok());
}

}  // namespace
}  // namespace vio::io
