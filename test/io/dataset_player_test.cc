#include "vio/io/dataset_player.h"

#include <string>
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
  Status AddImage(double t_cam, const cv::Mat& image) override {
    image_t.push_back(t_cam);
    EXPECT_EQ(image.type(), CV_8UC1);
    return refuse_images ? Status::Error("refused") : Status::Ok();
  }
  void AfterMeasurement() override { ++after; }

  std::vector<double> imu_t;
  std::vector<double> image_t;
  int after = 0;
  bool refuse_images = false;
};

StatusOr<EurocDataset> Micro() {
  EurocOpenOptions options;
  options.mode = ReadMode::kLenient;
  options.cameras = {0};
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
