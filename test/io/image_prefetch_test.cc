#include "vio/io/image_prefetch.h"

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_util.h"

namespace vio::io {
namespace {

using ::testing::HasSubstr;

/// Writes `count` distinct 8-bit PNGs and returns their paths; image i is filled with 10 * i.
std::vector<std::string> WriteImages(const std::string& dir, int count) {
  std::vector<std::string> paths;
  for (int i = 0; i < count; ++i) {
    cv::Mat image(12, 16, CV_8UC1, cv::Scalar(10 * i));
    image.at<uint8_t>(3, 5) = static_cast<uint8_t>(200 - i);
    paths.push_back(dir + "/" + std::to_string(i) + ".png");
    EXPECT_TRUE(cv::imwrite(paths.back(), image));
  }
  return paths;
}

class ImagePrefetcherTest : public ::testing::TestWithParam<int> {};

TEST_P(ImagePrefetcherTest, HandsOutEveryImageInOrderAsImreadDecodesIt) {
  const std::vector<std::string> paths = WriteImages(test::MakeTempDir("prefetch_order"), 9);
  ImagePrefetcher prefetcher(paths, GetParam(), cv::IMREAD_GRAYSCALE);
  for (const std::string& path : paths) {
    StatusOr<cv::Mat> image = prefetcher.Next(path);
    ASSERT_TRUE(image.ok()) << image.status().message();
    const cv::Mat expected = cv::imread(path, cv::IMREAD_GRAYSCALE);
    ASSERT_EQ(image->size(), expected.size());
    EXPECT_EQ(cv::countNonZero(*image != expected), 0) << path;
  }
  const StatusOr<cv::Mat> past_end = prefetcher.Next(paths.back());
  ASSERT_FALSE(past_end.ok());
  EXPECT_THAT(past_end.status().message(), HasSubstr("after the last"));
}

TEST_P(ImagePrefetcherTest, AnUnreadableFileGivesAnEmptyImageAndTheNextOnesStillCome) {
  std::vector<std::string> paths = WriteImages(test::MakeTempDir("prefetch_missing"), 3);
  paths.insert(paths.begin() + 1, paths.front() + ".missing.png");
  ImagePrefetcher prefetcher(paths, GetParam(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(prefetcher.Next(paths[0])->empty());
  const StatusOr<cv::Mat> missing = prefetcher.Next(paths[1]);
  ASSERT_TRUE(missing.ok());
  EXPECT_TRUE(missing->empty());
  EXPECT_FALSE(prefetcher.Next(paths[2])->empty());
  EXPECT_FALSE(prefetcher.Next(paths[3])->empty());
}

TEST_P(ImagePrefetcherTest, AskingOutOfOrderIsAnErrorNamingBothFiles) {
  const std::vector<std::string> paths = WriteImages(test::MakeTempDir("prefetch_skip"), 3);
  ImagePrefetcher prefetcher(paths, GetParam(), cv::IMREAD_GRAYSCALE);
  const StatusOr<cv::Mat> skipped = prefetcher.Next(paths[1]);
  ASSERT_FALSE(skipped.ok());
  EXPECT_THAT(skipped.status().message(), HasSubstr(paths[1]));
  EXPECT_THAT(skipped.status().message(), HasSubstr(paths[0]));
  EXPECT_TRUE(prefetcher.Next(paths[0]).ok());  // the refused call consumed nothing
}

TEST_P(ImagePrefetcherTest, StopsCleanlyWhenDestroyedBeforeTheEnd) {
  const std::vector<std::string> paths = WriteImages(test::MakeTempDir("prefetch_stop"), 20);
  ImagePrefetcher prefetcher(paths, GetParam(), cv::IMREAD_GRAYSCALE);
  EXPECT_TRUE(prefetcher.Next(paths[0]).ok());
}

INSTANTIATE_TEST_SUITE_P(Depths, ImagePrefetcherTest, ::testing::Values(0, 1, 4));

}  // namespace
}  // namespace vio::io
