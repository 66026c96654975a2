// vio_track: runs one camera's FeatureTracker over an EuRoC sequence and reports track quality and
// timing.
//
//   vio_track --dataset DIR --out DIR [--camera I] [--draw] [--config FILE] [--mask PNG] [--repeat N]
//
// Writes <out>/frames.csv (per-frame stats), <out>/summary.json and, with --draw,
// <out>/draw/<t_ns>.png. With groundtruth, geometric errors use T_w_c = T_w_b(t) * T_b_c with
// T_w_b interpolated at the exposure times t_cam + td (IMU clock). T_b_c and td are the simulator's
// truth (mav0/truth.yaml with any vio_timeshift records applied) when the sequence has one, else
// sensor.yaml's: the epipolar figures then measure the tracks, not a time-offset error.
// Timing covers FeatureTracker::Process only (not PNG decoding), on one OpenCV thread by default:
// time_ms_* is the thread's CPU time (what one core spends), wall_time_ms_* the elapsed time;
// --repeat N runs the sequence N times for more timing samples (stats come from the first pass).

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vio/core/cpu_time.h"
#include "vio/core/pose_interpolation.h"
#include "vio/core/stats.h"
#include "vio/core/time.h"
#include "vio/frontend/feature_tracker.h"
#include "vio/frontend/track_evaluation.h"
#include "vio/io/euroc.h"
#include "vio/io/json.h"
#include "vio/io/options_frontend.h"
#include "vio/io/yaml_util.h"
#include "vio/sim/output.h"

DEFINE_string(dataset, "", "EuRoC ASL folder (holding mav0/ or mav0 itself)");
DEFINE_string(out, "", "Output folder (created)");
DEFINE_int32(camera, 0, "Camera index (cam<I>)");
DEFINE_bool(draw, false, "Write images with the tracks drawn to <out>/draw/");
DEFINE_string(config, "", "YAML file with a 'frontend:' mapping (defaults otherwise)");
DEFINE_string(mask, "", "Optional 8-bit mask PNG (zero = never track there)");
DEFINE_int32(repeat, 1, "Passes over the sequence for timing (stats from the first pass)");
DEFINE_int32(opencv_threads, 1, "OpenCV worker threads (1 = the single-core figure)");

namespace {

namespace fs = std::filesystem;
using vio::Status;
using vio::StatusOr;

/// Points drawn per track: enough to show direction without clutter.
constexpr size_t kTrailLength = 10;

struct FrameRow {
  vio::TimestampNs t_ns = 0;
  vio::FrameStats stats;
  int features = 0;
  double time_ms = 0.0;
};

StatusOr<vio::FrontendOptions> LoadOptions(const std::string& path) {
  vio::FrontendOptions options;
  if (path.empty()) return options;
  auto root = vio::io::LoadYamlFile(path);
  if (!root.ok()) return root.status();
  const vio::io::YamlReader reader(*root, path);
  if (!reader.Has("frontend")) return reader.Error("frontend", "the file has no 'frontend' mapping");
  if (Status s = vio::io::ReadFrontendOptions(reader.Child("frontend"), &options); !s.ok()) return s;
  return options;
}

StatusOr<cv::Mat> LoadMask(const std::string& path) {
  if (path.empty()) return cv::Mat();
  cv::Mat mask = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (mask.empty()) return Status::Error(path + ": cannot read the mask image");
  return mask;
}

/// Camera poses at the exposures of the images, from the groundtruth body poses.
std::vector<std::optional<vio::Pose>> CameraPoses(const vio::io::EurocDataset& dataset,
                                                  const std::vector<vio::io::ImageRecord>& images,
                                                  const vio::sim::CameraTruth& calibration) {
  std::vector<double> times;
  std::vector<vio::Pose> poses;
  for (const auto& gt : dataset.groundtruth()) {
    times.push_back(vio::NsToSeconds(gt.t_ns));
    poses.emplace_back(gt.q_w_b, gt.p_w_b);
  }
  std::vector<std::optional<vio::Pose>> out;
  for (const auto& image : images) {
    const double t_imu = vio::CameraToImuTime(vio::NsToSeconds(image.t_ns), calibration.td);
    auto T_w_b = vio::InterpolatePose(times, poses, t_imu);
    out.push_back(T_w_b ? std::optional<vio::Pose>(*T_w_b * calibration.T_b_c) : std::nullopt);
  }
  return out;
}

cv::Scalar TrackColor(int length) {
  // Red for new tracks fading to green for long ones (BGR).
  const double a = std::min(1.0, length / 20.0);
  return cv::Scalar(0, 255 * a, 255 * (1.0 - a));
}

Status DrawFrame(const std::string& path, const cv::Mat& image, const vio::TrackedFrame& frame,
                 std::map<vio::FeatureId, std::vector<cv::Point2f>>* trails) {
  cv::Mat canvas;
  cv::cvtColor(image, canvas, cv::COLOR_GRAY2BGR);
  std::map<vio::FeatureId, std::vector<cv::Point2f>> next;
  for (const auto& f : frame.features) {
    std::vector<cv::Point2f> trail;
    if (auto it = trails->find(f.id); it != trails->end()) trail = std::move(it->second);
    trail.emplace_back(static_cast<float>(f.pixel.x()), static_cast<float>(f.pixel.y()));
    if (trail.size() > kTrailLength) trail.erase(trail.begin());
    const cv::Scalar color = TrackColor(f.track_length);
    for (size_t i = 1; i < trail.size(); ++i) cv::line(canvas, trail[i - 1], trail[i], color, 1, cv::LINE_AA);
    cv::circle(canvas, trail.back(), 3, color, 1, cv::LINE_AA);
    next.emplace(f.id, std::move(trail));
  }
  trails->swap(next);
  if (!cv::imwrite(path, canvas)) return Status::Error(path + ": cannot write the drawing");
  return Status::Ok();
}

Status WriteFramesCsv(const std::string& path, const std::vector<FrameRow>& rows) {
  std::ofstream out(path);
  if (!out) return Status::Error(path + ": cannot open for writing");
  out << "#t_ns,features,tracked,detected,lost_klt,rejected_fb,rejected_ransac,removed_crowded,reset,time_ms\n";
  for (const FrameRow& r : rows) {
    const vio::FrameStats& s = r.stats;
    out << r.t_ns << ',' << r.features << ',' << s.tracked << ',' << s.detected << ',' << s.lost_klt << ','
        << s.rejected_fb << ',' << s.rejected_ransac << ',' << s.removed_crowded << ',' << (s.reset ? 1 : 0) << ','
        << r.time_ms << '\n';
  }
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

vio::io::Json OptionalNumber(const std::optional<double>& v) { return v ? vio::io::Json(*v) : vio::io::Json(); }

Status Run() {
  if (FLAGS_dataset.empty() || FLAGS_out.empty()) return Status::Error("--dataset and --out are required");
  if (FLAGS_repeat < 1) return Status::Error("--repeat must be >= 1");
  cv::setNumThreads(FLAGS_opencv_threads);

  auto options = LoadOptions(FLAGS_config);
  if (!options.ok()) return options.status();
  auto mask = LoadMask(FLAGS_mask);
  if (!mask.ok()) return mask.status();
  vio::io::EurocOpenOptions open_options;
  open_options.mode = vio::io::ReadMode::kLenient;
  open_options.cameras = {FLAGS_camera};
  auto dataset = vio::io::EurocDataset::Open(FLAGS_dataset, open_options);
  if (!dataset.ok()) return dataset.status();
  for (const std::string& problem : dataset->report().problems) LOG(WARNING) << "skipped: " << problem;

  const vio::CameraCalibration& calibration = dataset->calibration().cameras.at(0);
  auto camera = calibration.MakeModel();
  if (!camera.ok()) return camera.status();
  auto tracker = vio::FeatureTracker::Create(*options, **camera, *mask);
  if (!tracker.ok()) return tracker.status();

  std::error_code ec;
  fs::create_directories(fs::path(FLAGS_out) / (FLAGS_draw ? "draw" : ""), ec);
  if (ec) return Status::Error(FLAGS_out + ": cannot create the output folder: " + ec.message());

  const auto& images = dataset->images(0);
  const auto truth = vio::sim::LookupCameraTruth(FLAGS_dataset, calibration);
  if (!truth.ok()) return truth.status();
  const auto poses = CameraPoses(*dataset, images, *truth);
  vio::TrackSequenceStats stats(**camera);
  std::vector<FrameRow> rows;
  std::vector<double> times_ms;
  std::vector<double> wall_times_ms;
  std::map<vio::FeatureId, std::vector<cv::Point2f>> trails;
  int errors = 0;
  for (int pass = 0; pass < FLAGS_repeat; ++pass) {
    tracker->Reset();
    for (size_t i = 0; i < images.size(); ++i) {
      const cv::Mat image = cv::imread(images[i].path, cv::IMREAD_UNCHANGED);
      const auto start = std::chrono::steady_clock::now();
      const double cpu_start = vio::ThreadCpuMs();
      auto frame = tracker->Process(vio::NsToSeconds(images[i].t_ns), image);
      const double ms = vio::ThreadCpuMs() - cpu_start;
      const double wall_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      if (!frame.ok()) {
        // A bad frame is dropped by the tracker; report it and go on.
        LOG(WARNING) << images[i].path << ": " << frame.status().message();
        errors += pass == 0 ? 1 : 0;
        continue;
      }
      times_ms.push_back(ms);
      wall_times_ms.push_back(wall_ms);
      if (pass > 0) continue;
      stats.Add(*frame, poses[i]);
      rows.push_back({images[i].t_ns, frame->stats, static_cast<int>(frame->features.size()), ms});
      if (FLAGS_draw) {
        const std::string path = (fs::path(FLAGS_out) / "draw" / (std::to_string(images[i].t_ns) + ".png")).string();
        if (Status s = DrawFrame(path, image, *frame, &trails); !s.ok()) return s;
      }
    }
  }
  if (rows.empty()) return Status::Error(FLAGS_dataset + ": no frame could be tracked");
  if (Status s = WriteFramesCsv((fs::path(FLAGS_out) / "frames.csv").string(), rows); !s.ok()) return s;

  const vio::TrackSequenceSummary summary = stats.Summary();
  vio::io::Json json = vio::io::Json::Object();
  json.Set("dataset", FLAGS_dataset)
      .Set("camera", FLAGS_camera)
      .Set("groundtruth_td_s", truth->td)
      .Set("groundtruth_calibration_source", truth->source)
      .Set("frames", summary.frames)
      .Set("frames_failed", errors)
      .Set("features_per_frame_mean", summary.features_per_frame_mean)
      .Set("track_length_mean", summary.track_length_mean)
      .Set("track_length_median", summary.track_length_median)
      .Set("ransac_reject_ratio", summary.ransac_reject_ratio)
      .Set("fb_reject_ratio", summary.fb_reject_ratio)
      .Set("epipolar_error_px_median", OptionalNumber(summary.epipolar_error_px_median))
      .Set("epipolar_error_px_p95", OptionalNumber(summary.epipolar_error_px_p95))
      .Set("rotation_only_error_px_median", OptionalNumber(summary.rotation_only_error_px_median))
      .Set("baseline_m_median", OptionalNumber(summary.baseline_m_median))
      .Set("time_ms_median", vio::Median(times_ms))
      .Set("time_ms_p99", vio::Percentile(times_ms, 0.99))
      .Set("time_ms_max", vio::Percentile(times_ms, 1.0))
      .Set("wall_time_ms_median", vio::Median(wall_times_ms))
      .Set("wall_time_ms_p99", vio::Percentile(wall_times_ms, 0.99))
      .Set("timed_frames", static_cast<int>(times_ms.size()))
      .Set("opencv_threads", FLAGS_opencv_threads)
      .Set("max_features", options->max_features);
  if (Status s = vio::io::WriteJsonFile((fs::path(FLAGS_out) / "summary.json").string(), json); !s.ok()) return s;
  std::printf("%s", json.Dump().c_str());
  std::printf("\n");
  return Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage("vio_track --dataset DIR --out DIR [--camera I] [--draw] [--config FILE]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  const Status status = Run();
  if (!status.ok()) {
    LOG(ERROR) << status.message();
    return 1;
  }
  return 0;
}
