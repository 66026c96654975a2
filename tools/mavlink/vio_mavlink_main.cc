// vio_mavlink: the runtime (vio::Runtime, the pipeline on its worker thread) on an EuRoC ASL
// sequence, its IMU-rate odometry sent as MAVLink 2 ODOMETRY (message 331) over UDP, as a
// companion computer would feed PX4 or ArduPilot.
//
//   vio_mavlink --dataset DIR --udp HOST:PORT [--out DIR] [--config FILE] [--realtime]
//               [--rate_hz R] [--max_seconds S] [--force_reset_at_s T] [--pose_covariance=false]
//
// Sends one message per propagated IMU-rate state once tracking (or at most R per second of data
// with --rate_hz), stamped with the state's IMU time (the dataset's clock, us); frames and
// covariance as in vio/mavlink/odometry.h; reset_counter counts the estimator's resets; quality is
// the share of the frontend's feature budget tracked in the newest frame (1..100; -1 after a
// reset until tracking again). --realtime replays the sequence at its own pace (images dropped
// if the runtime falls behind) instead of as fast as the runtime takes it. --force_reset_at_s
// leaves 0.5 s of IMU out from T s of data on, which makes the estimator fail (a test of the reset
// path). With --out: vio_run's trajectory.tum, trajectory.csv, calibration.csv and timing.csv of
// the same run, propagated.tum (every state sent, in our world frame), and mavlink.json (messages
// sent, latencies, counters, peak RSS).

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "vio/backend/runtime.h"
#include "vio/io/dataset_player.h"
#include "vio/io/euroc.h"
#include "vio/io/json.h"
#include "vio/io/options_pipeline.h"
#include "vio/io/process.h"
#include "vio/io/trajectory.h"
#include "vio/mavlink/odometry.h"
#include "vio/run/run_outputs.h"

DEFINE_string(dataset, "", "EuRoC ASL folder (holding mav0/ or mav0 itself)");
DEFINE_string(udp, "", "Where the ODOMETRY messages go: HOST:PORT (e.g. 127.0.0.1:14540)");
DEFINE_string(out, "", "Optional output folder (created): vio_run's files of this run, propagated.tum, mavlink.json");
DEFINE_string(config, "", "Pipeline YAML (configs/euroc_mono.yaml layout); code defaults when empty");
DEFINE_bool(realtime, false,
            "Replay at the sequence's pace (the runtime's real-time mode) instead of as fast as it runs");
DEFINE_double(rate_hz, 0.0, "At most this many messages per second of data; 0 = every IMU-rate state");
DEFINE_double(max_seconds, 0.0, "Stop after this much camera data (s); 0 = the whole sequence");
DEFINE_double(force_reset_at_s, -1.0, "Leave 0.5 s of IMU out from this many seconds of data on (< 0: never)");
DEFINE_bool(pose_covariance, true,
            "Sets the config's backend.estimator.pose_covariance: the window's pose covariance in ODOMETRY "
            "(about 14 ms of processor time per frame on this machine; false: sent as unknown)");
DEFINE_int32(system_id, 1, "MAVLink system id (the vehicle's)");
DEFINE_int32(component_id, 197, "MAVLink component id (197: MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY)");
DEFINE_double(progress_every_s, 5.0, "Log a progress line every this many seconds of data");

namespace {

namespace fs = std::filesystem;
using vio::Status;
using vio::StatusOr;
using Clock = std::chrono::steady_clock;

/// The IMU left out by --force_reset_at_s (s).
constexpr double kForcedGapS = 0.5;

/// A UDP socket connected to HOST:PORT.
class UdpSender {
 public:
  static StatusOr<UdpSender> Open(const std::string& host_port) {
    const size_t colon = host_port.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size()) {
      return Status::Error("--udp " + host_port + ": expected HOST:PORT");
    }
    const std::string host = host_port.substr(0, colon), port = host_port.substr(colon + 1);
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (int e = getaddrinfo(host.c_str(), port.c_str(), &hints, &found); e != 0) {
      return Status::Error("--udp " + host_port + ": " + gai_strerror(e));
    }
    const int fd = socket(found->ai_family, found->ai_socktype, found->ai_protocol);
    const bool connected = fd >= 0 && connect(fd, found->ai_addr, found->ai_addrlen) == 0;
    freeaddrinfo(found);
    if (!connected) {
      if (fd >= 0) close(fd);
      return Status::Error("--udp " + host_port + ": cannot open a UDP socket to it");
    }
    return UdpSender(fd);
  }
  UdpSender(UdpSender&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  UdpSender& operator=(UdpSender&&) = delete;
  ~UdpSender() {
    if (fd_ >= 0) close(fd_);
  }
  /// False when the datagram could not be sent (e.g. nobody listens: ECONNREFUSED).
  bool Send(const std::vector<uint8_t>& bytes) const { return send(fd_, bytes.data(), bytes.size(), 0) >= 0; }

 private:
  explicit UdpSender(int fd) : fd_(fd) {}
  int fd_;
};

/// What goes out over MAVLink, on the runtime's worker thread.
class OdometrySink {
 public:
  OdometrySink(const UdpSender* udp, vio::TimestampNs origin_ns, int max_features)
      : udp_(udp),
        origin_ns_(origin_ns),
        max_features_(max_features),
        encoder_(static_cast<uint8_t>(FLAGS_system_id), static_cast<uint8_t>(FLAGS_component_id)) {}

  void OnFrame(const vio::PipelineFrameOutput& o) {
    if (o.stage == vio::PipelineStage::kReset) {
      ++resets_;
      quality_ = -1;
      pose_covariance_.reset();
    } else if (o.estimate) {
      quality_ = static_cast<int8_t>(std::clamp(100 * o.num_features / std::max(1, max_features_), 1, 100));
      pose_covariance_ = o.estimate->pose_covariance;
    }
  }

  void OnPropagated(const vio::PropagatedState& p) {
    if (FLAGS_rate_hz > 0.0 && last_sent_t_ && p.t_imu < *last_sent_t_ + 1.0 / FLAGS_rate_hz) return;
    last_sent_t_ = p.t_imu;
    vio::mavlink::OdometryMessage message;
    const vio::TimestampNs t_ns = origin_ns_ + vio::SecondsToNs(p.t_imu);
    message.time_usec = static_cast<uint64_t>(t_ns / 1000);
    const vio::Pose T_w_b(p.state.q_w_b, p.state.p_w_b);
    message.odometry = vio::mavlink::ToNed(T_w_b, p.state.v_w_b);
    message.reset_counter = static_cast<uint8_t>(resets_);
    message.quality = quality_;
    if (pose_covariance_) message.pose_covariance = vio::mavlink::CovarianceToNed(*pose_covariance_);
    if (udp_->Send(encoder_.Encode(message))) {
      ++sent_;
    } else {
      ++send_failed_;
    }
    sent_poses_.push_back({t_ns, T_w_b});
  }

  int64_t sent() const { return sent_; }
  int64_t send_failed() const { return send_failed_; }
  int resets() const { return resets_; }
  const vio::io::Trajectory& sent_poses() const { return sent_poses_; }

 private:
  const UdpSender* udp_;
  vio::TimestampNs origin_ns_;
  int max_features_;
  vio::mavlink::OdometryEncoder encoder_;
  int resets_ = 0;
  int8_t quality_ = 0;
  std::optional<vio::PoseCovariance> pose_covariance_;  // the newest estimate's
  std::optional<double> last_sent_t_;
  int64_t sent_ = 0;
  int64_t send_failed_ = 0;
  vio::io::Trajectory sent_poses_;
};

/// The dataset player's consumer: paces the replay (--realtime) or, as fast as the runtime goes,
/// waits for room in its queues (nothing dropped); leaves out the forced gap; pushes into the
/// runtime as drivers would.
class RuntimeConsumer : public vio::io::PlaybackConsumer {
 public:
  RuntimeConsumer(vio::Runtime* runtime, int max_queued_images)
      : runtime_(runtime), max_queued_images_(max_queued_images) {}

  Status AddImu(const vio::ImuSample& sample) override {
    Pace(sample.t);
    if (FLAGS_force_reset_at_s >= 0.0 && sample.t >= FLAGS_force_reset_at_s &&
        sample.t < FLAGS_force_reset_at_s + kForcedGapS) {
      ++imu_left_out_;
      return Status::Ok();
    }
    for (;;) {
      Status pushed = runtime_->PushImu(sample);
      if (FLAGS_realtime || pushed.code() != vio::StatusCode::kUnavailable) return pushed;
      std::this_thread::sleep_for(kRoomPoll);  // the IMU queue is full
    }
  }
  Status AddImage(int camera, double t_cam, const cv::Mat& image) override {
    Pace(t_cam);
    while (!FLAGS_realtime && runtime_->queued_images() >= max_queued_images_) std::this_thread::sleep_for(kRoomPoll);
    return runtime_->PushImage(camera, t_cam, image);
  }
  int imu_left_out() const { return imu_left_out_; }

 private:
  /// In real time, waits until the wall clock reaches the measurement's time since the first one.
  void Pace(double t) {
    if (!FLAGS_realtime) return;
    if (!first_) first_ = std::make_pair(t, Clock::now());
    std::this_thread::sleep_until(
        first_->second + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t - first_->first)));
  }

  /// How often a replay that waits for room looks again.
  static constexpr std::chrono::milliseconds kRoomPoll{1};

  vio::Runtime* runtime_;
  int max_queued_images_;
  std::optional<std::pair<double, Clock::time_point>> first_;
  int imu_left_out_ = 0;
};

vio::io::Json Latency(const vio::LatencySummary& l) {
  vio::io::Json json = vio::io::Json::Object();
  json.Set("count", static_cast<double>(l.count)).Set("median_ms", l.median_ms).Set("p99_ms", l.p99_ms);
  return json;
}

vio::io::Json CountersJson(const vio::RuntimeCounters& c) {
  vio::io::Json json = vio::io::Json::Object();
  json.Set("imu_pushed", static_cast<double>(c.imu_pushed))
      .Set("imu_refused_queue_full", static_cast<double>(c.imu_refused_queue_full))
      .Set("imu_refused_by_pipeline", static_cast<double>(c.imu_refused_by_pipeline))
      .Set("images_pushed", static_cast<double>(c.images_pushed))
      .Set("images_dropped_queue_full", static_cast<double>(c.images_dropped_queue_full))
      .Set("images_dropped_realtime", static_cast<double>(c.images_dropped_realtime))
      .Set("images_refused_by_pipeline", static_cast<double>(c.images_refused_by_pipeline))
      .Set("frames_out", static_cast<double>(c.frames_out))
      .Set("propagated_out", static_cast<double>(c.propagated_out))
      .Set("resets", static_cast<double>(c.resets));
  return json;
}

Status Run() {
  if (FLAGS_dataset.empty() || FLAGS_udp.empty()) return Status::Error("--dataset and --udp are required");
  if (!(FLAGS_rate_hz >= 0.0)) return Status::Error("--rate_hz must be >= 0");
  if (!(FLAGS_max_seconds >= 0.0)) return Status::Error("--max_seconds must be >= 0");
  if (!(FLAGS_progress_every_s > 0.0)) return Status::Error("--progress_every_s must be > 0");
  if (FLAGS_system_id < 1 || FLAGS_system_id > 255 || FLAGS_component_id < 0 || FLAGS_component_id > 255) {
    return Status::Error("--system_id must be 1..255 and --component_id 0..255");
  }
  StatusOr<UdpSender> udp = UdpSender::Open(FLAGS_udp);
  if (!udp.ok()) return udp.status();
  StatusOr<vio::PipelineOptions> options = vio::io::LoadPipelineOptions(FLAGS_config);
  if (!options.ok()) return options.status();
  options->backend.estimator.pose_covariance = FLAGS_pose_covariance;
  vio::io::EurocOpenOptions open_options;
  open_options.mode = vio::io::ReadMode::kLenient;
  open_options.cameras = {0};
  StatusOr<vio::io::EurocDataset> dataset = vio::io::EurocDataset::Open(FLAGS_dataset, open_options);
  if (!dataset.ok()) return dataset.status();
  for (const std::string& problem : dataset->report().problems) LOG(WARNING) << "dataset: " << problem;
  if (dataset->imu().empty() || dataset->images(0).empty()) {
    return Status::Error(FLAGS_dataset + ": no IMU or no cam0 images");
  }
  if (!FLAGS_out.empty()) {
    std::error_code ec;
    fs::create_directories(FLAGS_out, ec);
    if (ec) return Status::Error(FLAGS_out + ": cannot create the output folder: " + ec.message());
  }

  vio::PipelineSensors sensors;
  sensors.cameras = {dataset->calibration().cameras[0]};
  sensors.imu_noise = dataset->calibration().imu.noise;
  vio::RuntimeOptions runtime_options;
  runtime_options.realtime = FLAGS_realtime;
  StatusOr<std::unique_ptr<vio::Runtime>> runtime = vio::Runtime::Create(*options, sensors, runtime_options);
  if (!runtime.ok()) return runtime.status();

  vio::io::DatasetPlayerOptions play_options;
  play_options.max_seconds = FLAGS_max_seconds;
  StatusOr<vio::io::DatasetPlayer> player = vio::io::DatasetPlayer::Create(*dataset, play_options);
  if (!player.ok()) return player.status();
  const vio::TimestampNs origin_ns = player->origin_ns();

  const Clock::time_point start = Clock::now();
  StatusOr<vio::run::RunRecorder> recorder =
      vio::run::RunRecorder::Create(FLAGS_out, {sensors.cameras[0].name}, origin_ns, start, FLAGS_progress_every_s);
  if (!recorder.ok()) return recorder.status();
  OdometrySink sink(&*udp, origin_ns, options->frontend.max_features);
  vio::RuntimeCallbacks callbacks;
  callbacks.on_frame = [&](const vio::PipelineFrameOutput& o) {
    sink.OnFrame(o);
    recorder->Add(o);
  };
  callbacks.on_propagated = [&](const vio::PropagatedState& p) { sink.OnPropagated(p); };
  callbacks.on_health = [](const vio::RuntimeHealth& h) {
    LOG(INFO) << "health: " << vio::ToString(h.stage) << (h.last_failure.empty() ? "" : "; last failure: ")
              << h.last_failure;
  };
  if (Status s = (*runtime)->SetCallbacks(std::move(callbacks)); !s.ok()) return s;
  if (Status s = (*runtime)->Start(); !s.ok()) return s;
  RuntimeConsumer consumer(runtime->get(), runtime_options.max_queued_images);
  const StatusOr<vio::io::PlaybackStats> played = player->Play(&consumer);
  (*runtime)->Stop();  // joins the worker: the recorder and the sink are this thread's again
  if (!played.ok()) return played.status();
  const double wall_s = vio::run::WallSecondsSince(start);
  const vio::RuntimeHealth health = (*runtime)->health();

  std::printf(
      "sent %lld ODOMETRY messages to %s (%lld failed), %d reset(s); image -> pose %.2f ms median, %.2f ms p99; "
      "IMU -> state %.3f ms median, %.3f ms p99; %lld images dropped (real time); worker CPU %.2f s in %.2f s; "
      "peak RSS %.0f MiB\n",
      static_cast<long long>(sink.sent()), FLAGS_udp.c_str(), static_cast<long long>(sink.send_failed()), sink.resets(),
      health.image_to_pose.median_ms, health.image_to_pose.p99_ms, health.imu_to_propagated.median_ms,
      health.imu_to_propagated.p99_ms, static_cast<long long>(health.counters.images_dropped_realtime),
      health.worker_cpu_s, wall_s, vio::io::PeakRssMb());
  if (FLAGS_out.empty()) return Status::Ok();

  if (Status s = recorder->Finish(); !s.ok()) return s;
  if (Status s = vio::io::WriteTum((fs::path(FLAGS_out) / "propagated.tum").string(), sink.sent_poses()); !s.ok())
    return s;
  vio::io::Json summary = vio::io::Json::Object();
  summary.Set("dataset", FLAGS_dataset)
      .Set("udp", FLAGS_udp)
      .Set("realtime", FLAGS_realtime)
      .Set("rate_hz", FLAGS_rate_hz)
      .Set("messages_sent", static_cast<double>(sink.sent()))
      .Set("messages_failed", static_cast<double>(sink.send_failed()))
      .Set("resets", sink.resets())
      .Set("imu_left_out", consumer.imu_left_out())
      .Set("frames_refused", played->frames_refused)
      .Set("imu_refused", played->imu_refused)
      .Set("wall_s", wall_s)
      .Set("image_to_pose", Latency(health.image_to_pose))
      .Set("imu_to_propagated", Latency(health.imu_to_propagated))
      .Set("counters", CountersJson(health.counters))
      .Set("worker_cpu_s", health.worker_cpu_s)
      .Set("peak_rss_mb", vio::io::PeakRssMb());
  return vio::io::WriteJsonFile((fs::path(FLAGS_out) / "mavlink.json").string(), summary);
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage(
      "vio_mavlink --dataset DIR --udp HOST:PORT [--out DIR] [--config FILE] [--realtime] [--rate_hz R]");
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
