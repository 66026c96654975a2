#include "vio/io/dataset_player.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>

#include "vio/io/image_prefetch.h"

namespace vio::io {
namespace {

using Clock = std::chrono::steady_clock;

double WallSeconds(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

StatusOr<DatasetPlayer> DatasetPlayer::Create(const EurocDataset& dataset, const DatasetPlayerOptions& options) {
  if (dataset.imu().empty() || dataset.num_cameras() == 0) {
    return Status::Error("dataset player: the dataset has no IMU or no camera");
  }
  for (int k = 0; k < dataset.num_cameras(); ++k) {
    if (dataset.images(k).empty()) {
      return Status::Error("dataset player: no images of " + dataset.calibration().cameras[k].name);
    }
  }
  if (!std::isfinite(options.time_shift_s)) return Status::Error("dataset player: time_shift_s must be finite");
  if (!(options.max_seconds >= 0.0)) return Status::Error("dataset player: max_seconds must be >= 0");
  if (options.prefetch_images < 0) return Status::Error("dataset player: prefetch_images must be >= 0");
  return DatasetPlayer(dataset, options);
}

StatusOr<PlaybackStats> DatasetPlayer::Play(PlaybackConsumer* consumer) const {
  PlaybackStats stats;
  // The images in the order the stream hands them out, every camera's.
  std::vector<std::string> image_paths;
  TimestampNs first_image_ns = dataset_->images(0).front().t_ns;
  EurocDataset::Stream listing = dataset_->MakeStream();
  while (std::optional<Measurement> m = listing.Next()) {
    if (const auto* record = std::get_if<ImageRecord>(&*m)) {
      image_paths.push_back(record->path);
      first_image_ns = std::min(first_image_ns, record->t_ns);
    }
  }
  const double first_image_t = Seconds(first_image_ns) + options_.time_shift_s;
  ImagePrefetcher images(std::move(image_paths), options_.prefetch_images, cv::IMREAD_GRAYSCALE);
  EurocDataset::Stream stream = dataset_->MakeStream();
  while (std::optional<Measurement> m = stream.Next()) {
    if (const auto* imu = std::get_if<ImuRecord>(&*m)) {
      ImuSample sample = ToImuSample(*imu);
      sample.t = Seconds(imu->t_ns);
      if (Status s = consumer->AddImu(sample); !s.ok()) {
        ++stats.imu_refused;
        LOG(WARNING) << "imu0: " << s.message();
      }
    } else {
      const auto& record = std::get<ImageRecord>(*m);
      const double t_cam = Seconds(record.t_ns) + options_.time_shift_s;
      if (options_.max_seconds > 0.0 && t_cam - first_image_t > options_.max_seconds) break;
      const Clock::time_point read_start = Clock::now();
      StatusOr<cv::Mat> image_or = images.Next(record.path);
      if (!image_or.ok()) return image_or.status();
      const cv::Mat image = std::move(image_or).value();
      stats.image_read_s += WallSeconds(read_start);
      ++stats.images_read;
      if (image.empty()) {
        ++stats.images_unreadable;
        LOG(WARNING) << record.path << ": cannot read the image; skipped";
        continue;
      }
      if (Status s = consumer->AddImage(record.camera, t_cam, image); !s.ok()) {
        ++stats.frames_refused;
        LOG(WARNING) << record.path << ": " << s.message();
      }
    }
    consumer->AfterMeasurement();
  }
  return stats;
}

}  // namespace vio::io
