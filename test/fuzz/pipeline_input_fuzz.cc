// libFuzzer harness: VioPipeline's input API fed an arbitrary interleaving of IMU samples and small
// images decoded from the fuzzer's bytes. Stamps step forward, repeat or go back, and may be NaN
// or infinite; IMU values may be NaN, infinite or huge; images may be empty, odd-sized, of another
// depth or channel count. Every call must return (a Status or a rejected frame), never crash.
//
// Byte stream: a sequence of records, each an opcode byte followed by its operands (missing
// trailing bytes read as zero):
//   op % 4 == 0, 1: IMU sample   dt(1) gyro(3) accel(3)
//   op % 4 == 2:    image        dt(1) width(1) height(1) kind(1) seed(1)  (see DecodeImage)
//   op % 4 == 3:    Flush() then TakeOutputs()
// Small options (tiny images, few features, short windows) keep one input in milliseconds.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include <glog/logging.h>
#include <opencv2/core.hpp>

#include "vio/backend/pipeline.h"

namespace {

/// Reads the input byte by byte; past the end every byte is 0.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool done() const { return pos_ >= size_; }
  uint8_t Next() { return pos_ < size_ ? data_[pos_++] : 0; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

/// Time step (s) from one byte: mostly forward at IMU/camera-like rates, sometimes zero (duplicate),
/// backward, a long gap or a non-finite stamp.
double DecodeStep(uint8_t b) {
  switch (b) {
    case 0: return 0.0;
    case 1: return -0.01;
    case 2: return -1.0;
    case 3: return 2.0;
    case 4: return std::numeric_limits<double>::quiet_NaN();
    case 5: return std::numeric_limits<double>::infinity();
    case 6: return -std::numeric_limits<double>::infinity();
    default: return 0.0005 * (b - 6);  // 0.5 ms .. 125 ms
  }
}

/// A measurement value from one byte: small values around a level, or a special value.
double DecodeValue(uint8_t b, double level) {
  switch (b) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    case 3: return 1e300;
    case 4: return -1e300;
    default: return level + 0.02 * (static_cast<int>(b) - 128);
  }
}

vio::PipelineOptions SmallOptions() {
  vio::PipelineOptions options;
  options.frontend.max_features = 16;
  options.frontend.min_distance_px = 3.0;
  options.frontend.grid_cols = 2;
  options.frontend.grid_rows = 2;
  options.frontend.detection_level = 0;
  options.frontend.pyramid_levels = 1;
  options.frontend.window_size_px = 5;
  options.frontend.affine_half_window_px = 3;
  options.initializer.keyframes.min_parallax_px = 1.0;
  options.initializer.keyframes.min_tracked_features = 6;
  options.initializer.keyframes.min_keyframes = 5;
  options.initializer.keyframes.max_keyframes = 8;
  options.initializer.sfm.min_common_features = 8;
  options.initializer.sfm.min_pnp_inliers = 6;
  options.initializer.convergence.max_data_time_s = 2.0;
  options.backend.estimator.max_solver_time_s = 0.0;
  return options;
}

vio::PipelineSensors SmallSensors() {
  vio::PipelineSensors sensors;
  vio::CameraCalibration camera;
  camera.width = 48;
  camera.height = 40;
  camera.params.resize(8);
  camera.params << 40.0, 40.0, 23.5, 19.5, 0.0, 0.0, 0.0, 0.0;
  sensors.cameras = {camera};
  return sensors;
}

/// An image of the decoded size and kind: 8-bit grey (the expected input) or, for some kinds,
/// 16-bit, 3-channel or float pixels, which the pipeline must reject. Calibrated-size images are a
/// 48x40 window at offset (width % 48, height % 40) of a 96x80 texture drawn from `seed`, so that
/// successive images with one seed show the texture moving and the tracker and the initializer
/// have something to work on; other sizes (0..63 each way, odd ones included) are noise.
cv::Mat DecodeImage(uint8_t width, uint8_t height, uint8_t kind, uint8_t seed) {
  static constexpr int kTypes[] = {CV_8UC1, CV_8UC1, CV_8UC1, CV_8UC1, CV_8UC1, CV_16UC1, CV_8UC3, CV_32FC1};
  const int type = kTypes[kind % 8];
  const bool calibrated = (kind & 0x80) == 0;
  const bool flat = (kind & 0x40) != 0;
  cv::RNG rng(seed);
  if (calibrated) {
    cv::Mat texture(80, 96, type);
    rng.fill(texture, cv::RNG::UNIFORM, 0, flat ? 1 : 256);
    return texture(cv::Rect(width % 48, height % 40, 48, 40)).clone();
  }
  cv::Mat image(height % 64, width % 64, type);
  if (!image.empty()) rng.fill(image, cv::RNG::UNIFORM, 0, flat ? 1 : 256);
  return image;
}

}  // namespace

// libFuzzer calls this once (the replay does not): the pipeline's per-frame warnings would cost
// more than the inputs themselves.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  FLAGS_minloglevel = google::GLOG_ERROR;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vio::PipelineOptions kOptions = SmallOptions();
  vio::StatusOr<vio::VioPipeline> pipeline = vio::VioPipeline::Create(kOptions, SmallSensors());
  if (!pipeline.ok()) {  // the harness's own configuration must be valid
    std::fprintf(stderr, "pipeline_input_fuzz: %s\n", pipeline.status().message().c_str());
    std::abort();
  }

  ByteReader in(data, size);
  double t_imu = 0.0;
  double t_cam = 0.0;
  while (!in.done()) {
    const uint8_t op = in.Next();
    if (op % 4 <= 1) {
      vio::ImuSample sample;
      t_imu += DecodeStep(in.Next());
      sample.t = t_imu;
      for (int i = 0; i < 3; ++i) sample.gyro[i] = DecodeValue(in.Next(), 0.0);
      for (int i = 0; i < 3; ++i) sample.accel[i] = DecodeValue(in.Next(), i == 2 ? 9.81 : 0.0);
      (void)pipeline->AddImu(sample);
      if (!std::isfinite(t_imu)) t_imu = 0.0;  // later stamps start over (backward, for the pipeline)
    } else if (op % 4 == 2) {
      t_cam += DecodeStep(in.Next());
      const uint8_t width = in.Next();
      const uint8_t height = in.Next();
      const uint8_t kind = in.Next();
      const uint8_t seed = in.Next();
      (void)pipeline->AddImage(t_cam, DecodeImage(width, height, kind, seed));
      if (!std::isfinite(t_cam)) t_cam = 0.0;
    } else {
      pipeline->Flush();
      (void)pipeline->TakeOutputs();
    }
  }
  pipeline->Flush();
  (void)pipeline->TakeOutputs();
  (void)pipeline->stats();
  return 0;
}
