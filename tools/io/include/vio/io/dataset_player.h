#pragma once
// Replays an EuRoC ASL dataset's imu0 and every camera it was opened with (cam0..camN, each at its
// own stamps) in time order into a consumer (a VioPipeline for vio_run; the MAVLink program and the
// batch tool to come), the one replay loop of the tools.
//
// Time: seconds inside count from the first IMU stamp (origin_ns), since absolute epoch seconds
// would leave a double only ~0.2 us of resolution; the stamps of every camera are moved by
// time_shift_s on the fly (every camera's true td changes by -time_shift_s, vio/core/time.h).
// Order: by raw stamp, the IMU before images on ties and cameras by index (EurocDataset::Stream). Images are decoded
// prefetch_images ahead on a worker thread (vio/io/image_prefetch.h); an unreadable image is
// reported and skipped. A sample or image the consumer refuses is logged and counted, and the
// replay goes on.

#include <string>

#include <opencv2/core.hpp>

#include "vio/core/imu.h"
#include "vio/core/status.h"
#include "vio/core/time.h"
#include "vio/io/euroc.h"

namespace vio::io {

struct DatasetPlayerOptions {
  double time_shift_s = 0.0;  ///< Added to every camera stamp (s).
  double max_seconds = 0.0;   ///< Stop after this much camera data (s, from the first image of any camera); 0 = all.
  int prefetch_images = 4;    ///< Images decoded ahead on a worker thread (0: on the caller's thread).
};

/// What the replay fed and what was refused.
struct PlaybackStats {
  int images_read = 0;
  int images_unreadable = 0;
  int frames_refused = 0;     ///< Images the consumer refused (its Status logged).
  int imu_refused = 0;        ///< IMU samples the consumer refused.
  double image_read_s = 0.0;  ///< Wall-clock the caller's thread waited for decoded images.
};

/// Where the replayed measurements go, in time order.
class PlaybackConsumer {
 public:
  virtual ~PlaybackConsumer() = default;
  virtual Status AddImu(const ImuSample& sample) = 0;
  /// An 8-bit grey image of dataset camera `camera` (EurocDataset's index: images(camera),
  /// calibration().cameras[camera]) at camera time t_cam (s, shifted).
  virtual Status AddImage(int camera, double t_cam, const cv::Mat& image) = 0;
  /// After every measurement, e.g. to drain the consumer's outputs.
  virtual void AfterMeasurement() {}
};

class DatasetPlayer {
 public:
  /// `dataset` must hold imu0 and images of every camera; it must outlive the player.
  static StatusOr<DatasetPlayer> Create(const EurocDataset& dataset, const DatasetPlayerOptions& options);

  /// Feeds every measurement (up to max_seconds of camera data) to `consumer`. An error only
  /// when the images cannot be handed out in order (a broken dataset listing).
  StatusOr<PlaybackStats> Play(PlaybackConsumer* consumer) const;

  /// The stamp seconds count from: the first IMU sample's.
  TimestampNs origin_ns() const { return origin_ns_; }
  /// Seconds since origin_ns (no shift).
  double Seconds(TimestampNs t_ns) const { return NsToSeconds(t_ns - origin_ns_); }

 private:
  DatasetPlayer(const EurocDataset& dataset, const DatasetPlayerOptions& options)
      : dataset_(&dataset), options_(options), origin_ns_(dataset.imu().front().t_ns) {}

  const EurocDataset* dataset_;
  DatasetPlayerOptions options_;
  TimestampNs origin_ns_;
};

}  // namespace vio::io
