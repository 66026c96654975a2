#include "vio/io/image_prefetch.h"

#include <utility>

#include <opencv2/imgcodecs.hpp>

namespace vio::io {

ImagePrefetcher::ImagePrefetcher(std::vector<std::string> paths, int depth, int imread_flags)
    : paths_(std::move(paths)), depth_(depth > 0 ? static_cast<size_t>(depth) : 0), imread_flags_(imread_flags) {
  if (depth_ > 0) worker_ = std::thread(&ImagePrefetcher::Work, this);
}

ImagePrefetcher::~ImagePrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
}

StatusOr<cv::Mat> ImagePrefetcher::Next(const std::string& path) {
  if (next_ >= paths_.size()) return Status::Error(path + ": asked for an image after the last of the prefetch list");
  if (paths_[next_] != path) {
    return Status::Error(path + ": asked for out of order; the prefetch list has " + paths_[next_] + " next");
  }
  ++next_;
  if (depth_ == 0) return cv::imread(path, imread_flags_);
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return !ready_.empty(); });
  cv::Mat image = std::move(ready_.front());
  ready_.pop_front();
  lock.unlock();
  changed_.notify_all();
  return image;
}

void ImagePrefetcher::Work() {
  for (const std::string& path : paths_) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return stop_ || ready_.size() < depth_; });
      if (stop_) return;
    }
    cv::Mat image = cv::imread(path, imread_flags_);  // outside the lock: this is the work
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ready_.push_back(std::move(image));
    }
    changed_.notify_all();
  }
}

}  // namespace vio::io
