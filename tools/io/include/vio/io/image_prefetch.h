#pragma once
// Image decoding ahead of the reader, for replaying a dataset.
//
// Decoding a compressed PNG costs about as much as tracking it (3-4 ms for 640x640 8-bit). A
// camera driver hands the estimator decoded frames; a dataset replay does not, so on a machine
// with a spare core the replay decodes the next images on a worker thread while the pipeline
// works on the current one. With depth 0 every image is decoded on the caller's thread when it is
// asked for, which is the single-core figure.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "vio/core/status.h"

namespace vio::io {

/// Hands out the images of a fixed list of files, in list order, decoded up to `depth` ahead.
class ImagePrefetcher {
 public:
  /// `paths` in the order they will be asked for; `imread_flags` as for cv::imread
  /// (cv::IMREAD_GRAYSCALE for the pipeline). depth 0 decodes on demand, with no thread.
  ImagePrefetcher(std::vector<std::string> paths, int depth, int imread_flags);
  /// Stops the worker after the image it is decoding.
  ~ImagePrefetcher();
  ImagePrefetcher(const ImagePrefetcher&) = delete;
  ImagePrefetcher& operator=(const ImagePrefetcher&) = delete;

  /// The next image of the list, which must be `path` (an error otherwise, naming both: the
  /// caller's order and the list disagree). An unreadable file gives an empty cv::Mat, as
  /// cv::imread does. Also an error after the last image.
  StatusOr<cv::Mat> Next(const std::string& path);

 private:
  void Work();

  const std::vector<std::string> paths_;
  const size_t depth_;
  const int imread_flags_;
  size_t next_ = 0;  // index of the next image handed out; touched only by the caller's thread

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<cv::Mat> ready_;  // decoded images paths_[next_], paths_[next_ + 1], ...
  bool stop_ = false;
  std::thread worker_;  // last: starts after the members it uses exist
};

}  // namespace vio::io
