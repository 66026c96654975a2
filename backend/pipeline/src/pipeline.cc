#include "vio/backend/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iterator>
#include <limits>
#include <utility>

#include <glog/logging.h>

#include "vio/backend/estimator.h"
#include "vio/core/cpu_time.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/preintegration.h"
#include "vio/core/time.h"
#include "vio/msckf/msckf.h"

namespace vio {
namespace {

/// Two stamps closer than this are the same frame (s); stamps come from integer nanoseconds.
constexpr double kSameStampTolerance = 1e-6;

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string SecondsText(double t) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6f", t);
  return buffer;
}

/// The initializer's state of its newest keyframe, in the estimator's output form.
EstimatorFrameOutput FromInitEstimate(const InitEstimate& estimate) {
  const KeyframeState& newest = estimate.keyframes.back();
  EstimatorFrameOutput out;
  out.t_cam = newest.t_cam;
  out.t_imu = CameraToImuTime(newest.t_cam, estimate.td);
  out.T_w_b = newest.T_w_b;
  out.v_w_b = newest.v_w_b;
  out.bg = estimate.bg;
  out.ba = estimate.ba;
  CameraEstimate camera;
  camera.T_b_c = estimate.T_b_c;
  camera.td = estimate.td;
  out.cameras = {camera};
  out.num_landmarks = static_cast<int>(estimate.points_w.size());
  return out;
}

/// The yaw rotation about the world z axis (gravity) closest to R (Frobenius norm), and its angle.
double YawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0) - R(0, 1), R(0, 0) + R(1, 1)); }

/// `estimate` (in world w) moved into the gravity-aligned world v by T_v_w (a yaw and a translation).
InitEstimate TransformWorld(const InitEstimate& estimate, const Pose& T_v_w) {
  InitEstimate moved = estimate;
  for (KeyframeState& k : moved.keyframes) {
    k.T_w_b = T_v_w * k.T_w_b;
    k.v_w_b = T_v_w.q() * k.v_w_b;
  }
  for (auto& [id, point] : moved.points_w) point = T_v_w * point;
  moved.q_w_c0 = T_v_w.q() * moved.q_w_c0;
  return moved;
}

/// The backend of the pipeline, as PipelineOptions::estimator chooses. A backend adds its options
/// to PipelineOptions and its case here.
StatusOr<std::unique_ptr<Estimator>> MakeEstimator(const PipelineOptions& options, const EstimatorSensors& sensors) {
  switch (options.estimator) {
    case EstimatorKind::kWindow: {
      StatusOr<SlidingWindowEstimator> window = SlidingWindowEstimator::Create(options.backend, sensors);
      if (!window.ok()) return Status::Error("estimator window: " + window.status().message());
      return std::unique_ptr<Estimator>(std::make_unique<SlidingWindowEstimator>(std::move(window).value()));
    }
    case EstimatorKind::kMsckf: {
      MsckfSensors msckf_sensors;
      msckf_sensors.cameras = sensors.cameras;
      msckf_sensors.imu_noise = sensors.imu_noise;
      StatusOr<MsckfEstimator> msckf = MsckfEstimator::Create(options.msckf, msckf_sensors);
      if (!msckf.ok()) return Status::Error("estimator msckf: " + msckf.status().message());
      return std::unique_ptr<Estimator>(std::make_unique<MsckfEstimator>(std::move(msckf).value()));
    }
  }
  return Status::Error("estimator: unknown kind");
}

}  // namespace

std::string ToString(PipelineStage stage) {
  switch (stage) {
    case PipelineStage::kInitializing: return "initializing";
    case PipelineStage::kTracking: return "tracking";
    case PipelineStage::kReset: return "reset";
    case PipelineStage::kRejected: return "rejected";
  }
  return "unknown";
}

Status PipelineSensors::Validate() const {
  // Any number of cameras: the estimator says how many it reads (Estimator::max_cameras()).
  if (Status s = ValidateCameras(cameras, std::numeric_limits<size_t>::max(), "sensors.cameras"); !s.ok()) return s;
  if (Status s = imu_noise.Validate(); !s.ok()) return Status::Error("sensors.imu_noise: " + s.message());
  return Status::Ok();
}

struct VioPipeline::Impl {
  /// A frame waiting for the IMU: an image to track or a frame already tracked.
  struct Pending {
    int camera = 0;
    double t = 0.0;
    cv::Mat image;
    std::optional<TrackedFrame> tracked;
    /// Staging (frontend_prediction_lag >= 1): the frame's ordinal at the FrontendStage, which holds
    /// its image or tracked frame instead.
    std::optional<int64_t> ordinal;
  };

  Impl(const PipelineOptions& options_in, const PipelineSensors& sensors_in, std::vector<FeatureTracker> trackers_in,
       Initializer initializer_in, std::unique_ptr<Estimator> estimator_in)
      : options(options_in),
        sensors(sensors_in),
        trackers(std::move(trackers_in)),
        initializer(std::move(initializer_in)),
        estimator(std::move(estimator_in)),
        last_enqueued_t(sensors.cameras.size()),
        last_tracked_t(sensors.cameras.size()),
        last_heard_imu_t(sensors.cameras.size()) {
    stats.cameras.resize(sensors.cameras.size());
    recent_bases.push_back(CurrentBasis());
  }

  int num_cameras() const { return static_cast<int>(sensors.cameras.size()); }
  Status Enqueue(Pending pending);
  void ProcessReady(bool flush);
  double RequiredImuTime(int camera, double t_cam) const;
  /// The deterministic runner: the frontend step (images only), then the backend step.
  void Process(Pending pending);
  /// The backend step: a tracked frame to the initializer or the estimator.
  void BackendStep(const TrackedFrame& frame, PipelineFrameOutput* out);
  std::optional<Eigen::Quaterniond> PredictRotation(int camera, double t_cam) const;
  /// What the frontend's prior reads from the state now (PredictionBasis).
  PredictionBasis CurrentBasis() const;
  bool staged() const { return options.staging.frontend_prediction_lag > 0; }
  /// Staging: the IMU time the queue's front waits for besides RequiredImuTime: its exposure under
  /// its basis's td, and every earlier frame's (the stage tracks them in order).
  double StagedImuTime(const Pending& front) const;
  /// Staging: a frame left the queue (its exposure time `needed_imu_t`, or unset): the next basis.
  void FrameLeft(std::optional<double> needed_imu_t);
  /// Camera `camera`'s newest extrinsic and td: the last estimate's, else the sensors' guess.
  CameraEstimate CurrentCalibration(int camera) const;
  void Initialize(const TrackedFrame& frame, PipelineFrameOutput* out);
  void HandOver(PipelineFrameOutput* out);
  void Track(const TrackedFrame& frame, PipelineFrameOutput* out);
  void RecoverFromFailure(const TrackedFrame& frame, PipelineFrameOutput* out);
  /// Starts the initializer over with `first_frame_t` as its first frame time.
  void RestartInitializer();
  void Reject(const std::string& message, PipelineFrameOutput* out);
  void CopyInitState(PipelineFrameOutput* out) const;
  void TrimImu();
  void TrimRecentFrames();
  /// Counts and remembers a gap before `sample` (before it enters the buffer).
  void NoteImuGap(const ImuSample& sample);
  /// Counts the gaps the estimator has now taken up to the state at t_imu.
  void CountBridgedGaps(double t_imu);
  /// Marks the cameras silent for too long at IMU time t_imu (CameraStats).
  void NoteSilentCameras(double t_imu);
  /// A frame of `camera` at stamp t_cam was accepted: ends its silence.
  void NoteCameraHeard(int camera, double t_cam);
  /// Starts carrying `last_good` forward (RecoveryOptions::continue_world_frame).
  void StartCarrying(const EstimatorFrameOutput& last_good);
  /// Carries the last good state forward to `frame`'s IMU time and remembers it there.
  void CarryTo(const TrackedFrame& frame);
  /// The initializer's estimate in the carried state's world, or unchanged when nothing is carried
  /// to its keyframes; `note` says what was done.
  InitEstimate ContinueWorldFrame(const InitEstimate& estimate, std::string* note);

  PipelineOptions options;
  PipelineSensors sensors;
  /// One per camera, indexed as sensors.cameras.
  std::vector<FeatureTracker> trackers;
  Initializer initializer;
  /// The backend (MakeEstimator: the sliding window or the MSCKF; or the caller's), any vio::Estimator.
  std::unique_ptr<Estimator> estimator;

  bool tracking = false;
  /// Frames of every camera waiting for the IMU, ordered by (stamp, camera).
  std::deque<Pending> queue;
  /// Per camera: stamp of the last frame accepted.
  std::vector<std::optional<double>> last_enqueued_t;
  /// (stamp, camera) of the last frame processed: a later arrival before it is refused.
  std::optional<std::pair<double, int>> last_processed;
  /// Per camera: stamp of the last frame the tracker (or the caller) delivered tracked.
  std::vector<std::optional<double>> last_tracked_t;
  /// Per camera: IMU time of its last accepted frame (stamp + the sensors' td guess), or of the
  /// first frame of any camera before its own first: silence is measured from it.
  std::vector<std::optional<double>> last_heard_imu_t;
  /// The one IMU buffer: frame release and the gyro prior here, read (never copied) by the
  /// initializer and the estimator; trimmed to what the oldest frame still in play may need.
  ImuBuffer imu;
  /// Frames given to the initializer, as far back as its window may reach.
  std::deque<TrackedFrame> recent_frames;
  std::optional<EstimatorFrameOutput> last_estimate;
  std::vector<PipelineFrameOutput> outputs;
  PipelineStats stats;
  /// IMU gaps seen while tracking, not yet taken by the estimator: [begin, end] IMU times.
  std::deque<std::pair<double, double>> open_gaps;

  // Staging (frontend_prediction_lag >= 1): the frontend step in the pipeline's own stage, or at the link.
  std::optional<FrontendStage> own_stage;
  FrontendLink* link = nullptr;
  /// Frames accepted (the next ordinal).
  int64_t frames_accepted = 0;
  /// The bases published after max(0, left - lag) ... left frames left the queue: the front's first.
  std::deque<PredictionBasis> recent_bases;
  /// The latest exposure (IMU time) a frame that left the queue waited for.
  double staged_floor_t = -std::numeric_limits<double>::infinity();

  /// The last good state before a failure, carried forward with the IMU (RecoveryOptions).
  struct Carried {
    double failed_t_imu = 0.0;  ///< IMU time of the last good state
    double t_imu = 0.0;         ///< IMU time of `state`
    NavState state;
    Eigen::Vector3d bg = Eigen::Vector3d::Zero();
    Eigen::Vector3d ba = Eigen::Vector3d::Zero();
    double td = 0.0;  ///< the last good td: frames map to IMU time t_cam + td
    /// No further propagation (RecoveryOptions::max_carry_s reached or the IMU lost).
    bool stopped = false;
    /// The carried state at each frame given to the initializer: camera stamp -> (IMU time, state).
    std::deque<std::pair<double, std::pair<double, NavState>>> at_frames;
  };
  std::optional<Carried> carried;
};

StatusOr<VioPipeline> VioPipeline::Create(const PipelineOptions& options, const PipelineSensors& sensors) {
  if (Status s = options.Validate(); !s.ok()) return Status::Error("pipeline options: " + s.message());
  if (Status s = sensors.Validate(); !s.ok()) return s;
  EstimatorSensors estimator_sensors;
  estimator_sensors.cameras = sensors.cameras;
  estimator_sensors.imu_noise = options.imu_noise_scale.Apply(sensors.imu_noise);
  StatusOr<std::unique_ptr<Estimator>> estimator = MakeEstimator(options, estimator_sensors);
  if (!estimator.ok()) return estimator.status();
  return Create(options, sensors, std::move(estimator).value());
}

StatusOr<VioPipeline> VioPipeline::Create(const PipelineOptions& options, const PipelineSensors& sensors,
                                          std::unique_ptr<Estimator> estimator) {
  if (Status s = options.Validate(); !s.ok()) return Status::Error("pipeline options: " + s.message());
  if (Status s = sensors.Validate(); !s.ok()) return s;
  if (estimator == nullptr) return Status::Error("pipeline: no estimator");
  if (static_cast<int>(sensors.cameras.size()) > estimator->max_cameras()) {
    return Status::Error("the estimator reads " + std::to_string(estimator->max_cameras()) +
                         " camera(s); sensors.cameras holds " + std::to_string(sensors.cameras.size()));
  }
  if (options.staging.frontend_prediction_lag > 0 && sensors.cameras.size() != 1) {
    return Status::Error("staging.frontend_prediction_lag " + std::to_string(options.staging.frontend_prediction_lag) +
                         " takes one camera; sensors.cameras holds " + std::to_string(sensors.cameras.size()));
  }
  StatusOr<std::vector<FeatureTracker>> trackers = MakeTrackers(options.frontend, sensors);
  if (!trackers.ok()) return trackers.status();

  InitializerSensors init_sensors;
  init_sensors.cameras = {sensors.camera0()};  // the initializer is monocular: camera 0
  init_sensors.imu_noise = options.imu_noise_scale.Apply(sensors.imu_noise);
  StatusOr<Initializer> initializer = Initializer::Create(options.initializer, init_sensors);
  if (!initializer.ok()) return initializer.status();

  auto impl = std::make_unique<Impl>(options, sensors, std::move(trackers).value(), std::move(initializer).value(),
                                     std::move(estimator));
  if (impl->staged()) {
    StatusOr<FrontendStage> stage = FrontendStage::Create(options, sensors);
    if (!stage.ok()) return stage.status();
    impl->own_stage = std::move(stage).value();
    impl->own_stage->PublishBasis(impl->recent_bases.front());
  }
  return VioPipeline(std::move(impl));
}

VioPipeline::VioPipeline(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VioPipeline::VioPipeline(VioPipeline&&) noexcept = default;
VioPipeline& VioPipeline::operator=(VioPipeline&&) noexcept = default;
VioPipeline::~VioPipeline() = default;

Status VioPipeline::AddImu(const ImuSample& sample) {
  Impl& p = *impl_;
  const bool finite = std::isfinite(sample.t) && sample.gyro.allFinite() && sample.accel.allFinite();
  Status added = finite ? p.options.imu_range.Check(sample) : Status::Ok();
  if (!added.ok()) {
    ++p.stats.imu_rejected_saturated;
  } else {
    if (finite && !p.imu.empty() && sample.t > p.imu.back().t) p.NoteImuGap(sample);
    added = p.imu.Add(sample);
    if (!added.ok()) ++(finite ? p.stats.imu_rejected_out_of_order : p.stats.imu_rejected_non_finite);
  }
  if (!added.ok()) {
    ++p.stats.imu_rejected;
    return added;
  }
  if (p.own_stage) {
    // The stage refuses exactly what the buffer refused: this sample passes there too.
    const Status staged = p.own_stage->AddImu(sample);
    CHECK(staged.ok()) << staged.message();
  }
  p.NoteSilentCameras(sample.t);
  if (p.tracking) p.estimator->Propagate(p.imu);
  p.TrimImu();
  p.ProcessReady(false);
  return Status::Ok();
}

Status VioPipeline::AddImage(double t_cam, const cv::Mat& image) { return AddImage(0, t_cam, image); }

Status VioPipeline::AddImage(int camera, double t_cam, const cv::Mat& image) {
  if (impl_->link != nullptr) return Status::Error("pipeline: the frontend is external (AddExternalFrame)");
  Impl::Pending pending;
  pending.camera = camera;
  pending.t = t_cam;
  pending.image = image.clone();
  return impl_->Enqueue(std::move(pending));
}

Status VioPipeline::AddTrackedFrame(const TrackedFrame& frame) {
  if (impl_->link != nullptr) return Status::Error("pipeline: the frontend is external (AddExternalFrame)");
  Impl::Pending pending;
  pending.camera = frame.camera;
  pending.t = frame.t;
  pending.tracked = frame;
  return impl_->Enqueue(std::move(pending));
}

StatusOr<TrackedFrame> VioPipeline::TrackImage(double t_cam, const cv::Mat& image,
                                               const std::optional<Eigen::Quaterniond>& R_prev_curr) {
  return TrackImage(0, t_cam, image, R_prev_curr);
}

StatusOr<TrackedFrame> VioPipeline::TrackImage(int camera, double t_cam, const cv::Mat& image,
                                               const std::optional<Eigen::Quaterniond>& R_prev_curr) {
  Impl& p = *impl_;
  if (camera < 0 || camera >= p.num_cameras()) return Status::Error("no camera " + std::to_string(camera));
  StatusOr<TrackedFrame> frame = p.trackers[camera].Process(t_cam, image, R_prev_curr);
  if (frame.ok()) TagCamera(camera, p.num_cameras(), &*frame);
  return frame;
}

std::optional<Eigen::Quaterniond> VioPipeline::RotationPrior(double t_cam) const { return RotationPrior(0, t_cam); }

std::optional<Eigen::Quaterniond> VioPipeline::RotationPrior(int camera, double t_cam) const {
  if (camera < 0 || camera >= impl_->num_cameras()) return std::nullopt;
  return impl_->PredictRotation(camera, t_cam);
}

void VioPipeline::Flush() {
  if (impl_->own_stage) impl_->own_stage->Close();
  impl_->ProcessReady(true);
}

Status VioPipeline::SetExternalFrontend(FrontendLink* link) {
  Impl& p = *impl_;
  if (!p.staged()) return Status::Error("pipeline: an external frontend needs staging.frontend_prediction_lag >= 1");
  if (link == nullptr) return Status::Error("pipeline: no frontend link");
  if (p.link != nullptr || p.stats.frames_received > 0 || !p.imu.empty() || p.stats.imu_rejected > 0) {
    return Status::Error("pipeline: SetExternalFrontend() only once, before any measurement");
  }
  p.own_stage.reset();
  p.link = link;
  p.link->PublishBasis(p.recent_bases.front());
  return Status::Ok();
}

Status VioPipeline::AddExternalFrame(int camera, double t_cam) {
  if (impl_->link == nullptr) return Status::Error("pipeline: no external frontend (SetExternalFrontend)");
  Impl::Pending pending;
  pending.camera = camera;
  pending.t = t_cam;
  return impl_->Enqueue(std::move(pending));
}

std::vector<PipelineFrameOutput> VioPipeline::TakeOutputs() {
  std::vector<PipelineFrameOutput> out;
  out.swap(impl_->outputs);
  return out;
}

bool VioPipeline::tracking() const { return impl_->tracking; }
const std::optional<PropagatedState>& VioPipeline::propagated() const { return impl_->estimator->propagated(); }
const InitResult& VioPipeline::init_result() const { return impl_->initializer.result(); }
const PipelineStats& VioPipeline::stats() const { return impl_->stats; }

Status VioPipeline::Impl::Enqueue(Pending pending) {
  if (pending.camera < 0 || pending.camera >= num_cameras()) {
    return Status::Error("frame of camera " + std::to_string(pending.camera) + ": the sensors hold " +
                         std::to_string(num_cameras()) + " camera(s)");
  }
  const std::string name = "frame of " + sensors.cameras[pending.camera].name;
  if (!std::isfinite(pending.t)) return Status::Error(name + ": time is not finite");
  std::optional<double>& last_t = last_enqueued_t[pending.camera];
  if (last_t && !(pending.t > *last_t)) {
    ++stats.cameras[pending.camera].frames_out_of_order;
    return Status::Error(name + " at t = " + SecondsText(pending.t) + " s: not after the previous frame (" +
                         SecondsText(*last_t) + " s)");
  }
  if (pending.tracked) {
    for (const FeatureObservation& f : pending.tracked->features) {
      if (f.camera != pending.camera) {
        return Status::Error(name + ": feature " + std::to_string(f.id) + " names camera " + std::to_string(f.camera));
      }
    }
  }
  const std::pair<double, int> key(pending.t, pending.camera);
  if (last_processed && key < *last_processed) {
    ++stats.cameras[pending.camera].frames_out_of_order;
    return Status::Error(name + " at t = " + SecondsText(pending.t) + " s: arrived after a later frame (" +
                         SecondsText(last_processed->first) + " s) was processed");
  }
  last_t = pending.t;
  if (staged()) {
    // The stage takes the frame (the external one took it already, with the same ordinal).
    if (own_stage) {
      const int64_t ordinal = pending.tracked ? own_stage->AddTrackedFrame(*pending.tracked)
                                              : own_stage->AddImage(pending.camera, pending.t, pending.image);
      CHECK_EQ(ordinal, frames_accepted);
    }
    pending.ordinal = frames_accepted++;
    pending.image = cv::Mat();
    pending.tracked.reset();
  }
  ++stats.frames_received;
  ++stats.cameras[pending.camera].frames_received;
  NoteCameraHeard(pending.camera, pending.t);
  // In (stamp, camera) order: cameras deliver on their own schedules.
  auto at = queue.end();
  while (at != queue.begin() && key < std::make_pair(std::prev(at)->t, std::prev(at)->camera)) --at;
  queue.insert(at, std::move(pending));
  if (static_cast<int>(queue.size()) > kMaxQueuedFrames) {
    PipelineFrameOutput out;
    out.camera = queue.front().camera;
    out.t_cam = queue.front().t;
    CopyInitState(&out);
    Reject("frame waited for IMU beyond the queue bound (" + std::to_string(kMaxQueuedFrames) + " frames)", &out);
    outputs.push_back(std::move(out));
    if (queue.front().ordinal) {
      // Tracked all the same (the stage may have done it already); the result is not taken.
      if (own_stage) own_stage->Discard(*queue.front().ordinal);
      if (link != nullptr) link->Discard(*queue.front().ordinal);
      const double needed_t = StagedImuTime(queue.front());
      queue.pop_front();
      FrameLeft(needed_t);
    } else {
      queue.pop_front();
    }
  }
  ProcessReady(false);
  return Status::Ok();
}

double VioPipeline::Impl::RequiredImuTime(int camera, double t_cam) const {
  if (tracking) return estimator->RequiredImuTime(camera, t_cam);
  // Camera 0's td is the initializer's to find within its bound; the others' guesses are as unsure.
  const double td_bound =
      options.initializer.td_mode == TimeOffsetMode::kEstimate ? options.initializer.gyro.max_abs_td_s : 0.0;
  return CameraToImuTime(t_cam, sensors.cameras[camera].td) + td_bound;
}

void VioPipeline::Impl::ProcessReady(bool flush) {
  while (!queue.empty()) {
    if (own_stage) own_stage->RunReady();
    const Pending& front = queue.front();
    double needed_t = RequiredImuTime(front.camera, front.t);
    if (front.ordinal) needed_t = std::max(needed_t, StagedImuTime(front));
    if (!flush && (imu.empty() || imu.back().t < needed_t)) return;
    Pending pending = std::move(queue.front());
    queue.pop_front();
    last_processed = std::make_pair(pending.t, pending.camera);
    const bool left_staged = pending.ordinal.has_value();
    const double staged_t = left_staged ? StagedImuTime(pending) : 0.0;
    Process(std::move(pending));
    if (left_staged) FrameLeft(staged_t);
  }
}

double VioPipeline::Impl::StagedImuTime(const Pending& front) const {
  const std::optional<double> exposure = PriorImuTime(options.frontend, recent_bases.front(), front.camera, front.t);
  return exposure ? std::max(staged_floor_t, *exposure) : staged_floor_t;
}

void VioPipeline::Impl::FrameLeft(std::optional<double> needed_imu_t) {
  if (needed_imu_t) staged_floor_t = std::max(staged_floor_t, *needed_imu_t);
  recent_bases.push_back(CurrentBasis());
  while (static_cast<int>(recent_bases.size()) > options.staging.frontend_prediction_lag + 1) recent_bases.pop_front();
  if (own_stage) own_stage->PublishBasis(recent_bases.back());
  if (link != nullptr) link->PublishBasis(recent_bases.back());
}

void VioPipeline::Impl::Process(Pending pending) {
  const Clock::time_point start = Clock::now();
  const double cpu_start = ThreadCpuMs();
  PipelineFrameOutput out;
  out.camera = pending.camera;
  out.t_cam = pending.t;
  TrackedFrame frame;
  if (pending.ordinal) {
    FrontendResult result;
    if (own_stage) {
      std::optional<FrontendResult> taken = own_stage->TakeResult(*pending.ordinal);
      CHECK(taken.has_value()) << "the stage has not tracked frame " << *pending.ordinal;
      result = std::move(*taken);
    } else {
      result = link->Take(*pending.ordinal);
    }
    out.times.frontend_ms = result.frontend_ms;
    out.times.frontend_cpu_ms = result.frontend_cpu_ms;
    if (!result.frame) {
      CopyInitState(&out);
      Reject("frontend: " + result.status.message(), &out);
      out.times.total_ms = MsSince(start) + out.times.frontend_ms;
      out.times.total_cpu_ms = ThreadCpuMs() - cpu_start + out.times.frontend_cpu_ms;
      outputs.push_back(std::move(out));
      return;
    }
    frame = std::move(*result.frame);
  } else if (pending.tracked) {
    frame = std::move(*pending.tracked);
  } else {
    const Clock::time_point frontend_start = Clock::now();
    const double frontend_cpu_start = ThreadCpuMs();
    StatusOr<TrackedFrame> tracked =
        trackers[pending.camera].Process(pending.t, pending.image, PredictRotation(pending.camera, pending.t));
    if (tracked.ok()) TagCamera(pending.camera, num_cameras(), &*tracked);
    out.times.frontend_ms = MsSince(frontend_start);
    out.times.frontend_cpu_ms = ThreadCpuMs() - frontend_cpu_start;
    if (!tracked.ok()) {
      CopyInitState(&out);
      Reject("frontend: " + tracked.status().message(), &out);
      out.times.total_ms = MsSince(start);
      out.times.total_cpu_ms = ThreadCpuMs() - cpu_start;
      outputs.push_back(std::move(out));
      return;
    }
    frame = std::move(tracked).value();
  }
  BackendStep(frame, &out);
  out.times.total_ms = MsSince(start);
  out.times.total_cpu_ms = ThreadCpuMs() - cpu_start;
  if (pending.ordinal) {
    out.times.total_ms += out.times.frontend_ms;
    out.times.total_cpu_ms += out.times.frontend_cpu_ms;
  }
  outputs.push_back(std::move(out));
}

void VioPipeline::Impl::BackendStep(const TrackedFrame& frame, PipelineFrameOutput* out) {
  last_tracked_t[frame.camera] = frame.t;
  out->num_features = static_cast<int>(frame.features.size());
  if (tracking) {
    Track(frame, out);
  } else if (frame.camera == 0) {
    if (carried) CarryTo(frame);
    Initialize(frame, out);
  } else {
    // The initializer reads camera 0 only; the other cameras' tracks continue for the estimator.
    CopyInitState(out);
    out->stage = PipelineStage::kInitializing;
    out->message = "waiting for the initializer (camera 0)";
  }
}

CameraEstimate VioPipeline::Impl::CurrentCalibration(int camera) const {
  if (last_estimate) {
    for (const CameraEstimate& c : last_estimate->cameras) {
      if (c.camera == camera) return c;
    }
  }
  CameraEstimate guess;
  guess.camera = camera;
  guess.T_b_c = sensors.cameras[camera].T_b_c;
  guess.td = sensors.cameras[camera].td;
  return guess;
}

PredictionBasis VioPipeline::Impl::CurrentBasis() const {
  PredictionBasis basis;
  for (int camera = 0; camera < num_cameras(); ++camera) basis.cameras.push_back(CurrentCalibration(camera));
  if (last_estimate) {
    basis.bg = last_estimate->bg;
  } else if (options.initializer.extrinsic_mode == ExtrinsicMode::kUnknown) {
    basis.rotation_known = false;  // No camera-IMU rotation to map the gyro into the camera yet.
  } else if (initializer.result().static_prior) {
    basis.bg = initializer.result().static_prior->bg;
  }
  return basis;
}

std::optional<Eigen::Quaterniond> VioPipeline::Impl::PredictRotation(int camera, double t_cam) const {
  const std::optional<double>& last_t = last_tracked_t[camera];
  if (!options.frontend.use_rotation_prediction || !last_t) return std::nullopt;
  return PredictRotationFrom(imu, CurrentBasis(), camera, *last_t, t_cam);
}

void VioPipeline::Impl::Initialize(const TrackedFrame& frame, PipelineFrameOutput* out) {
  const Clock::time_point start = Clock::now();
  const Status added = initializer.AddFrame(frame, imu);
  out->times.initializer_ms = MsSince(start);
  CopyInitState(out);
  if (!added.ok()) {
    Reject("initializer: " + added.message(), out);
    return;
  }
  out->stage = PipelineStage::kInitializing;
  out->message = initializer.result().message;
  recent_frames.push_back(frame);
  TrimRecentFrames();
  const InitResult& result = initializer.result();
  if (result.status == InitStatus::kSucceeded) {
    HandOver(out);
  } else if (result.status == InitStatus::kFailed) {
    LOG(WARNING) << "initializer gave up at t_cam = " << SecondsText(frame.t) << " s (" << ToString(result.reason)
                 << ": " << result.message << "); starting over";
    ++stats.initializer_restarts;
    RestartInitializer();
  }
}

void VioPipeline::Impl::HandOver(PipelineFrameOutput* out) {
  const InitEstimate& estimate = *initializer.result().estimate;
  const Clock::time_point start = Clock::now();
  const double newest_t = estimate.keyframes.back().t_cam;
  std::vector<TrackedFrame> window;
  std::vector<const TrackedFrame*> later;
  for (const TrackedFrame& f : recent_frames) {
    if (f.t <= newest_t + kSameStampTolerance) {
      window.push_back(f);
    } else {
      later.push_back(&f);
    }
  }
  std::string continuation;
  const InitEstimate start_estimate = carried ? ContinueWorldFrame(estimate, &continuation) : estimate;
  estimator->Reset();
  const Status started = estimator->Start(start_estimate, window, imu);
  if (!started.ok()) {
    out->times.estimator_ms = MsSince(start);
    out->message = "hand-over failed: " + started.message();
    LOG(WARNING) << out->message << "; starting the initializer over";
    ++stats.initializer_restarts;
    RestartInitializer();
    return;
  }
  tracking = true;
  ++stats.initializations;
  if (!continuation.empty()) {
    ++stats.world_frame_continuations;
    out->message += "; " + continuation;
    LOG(INFO) << continuation;
  }
  carried.reset();
  // Frames the initializer saw after its newest keyframe continue the estimator's window.
  for (const TrackedFrame* f : later) {
    if (StatusOr<EstimatorFrameOutput> r = estimator->AddFrame(*f, imu); !r.ok()) {
      LOG(WARNING) << "hand-over: estimator rejected the frame at t_cam = " << SecondsText(f->t)
                   << " s: " << r.status().message();
    }
  }
  out->times.estimator_ms = MsSince(start);
  out->estimate = FromInitEstimate(start_estimate);
  last_estimate = out->estimate;
  recent_frames.clear();
  LOG(INFO) << "initialized at t_cam = " << SecondsText(newest_t) << " s after " << initializer.result().data_time_s
            << " s of data: td = " << estimate.td * 1e3 << " ms, p_b_c = " << estimate.T_b_c.p().transpose();
}

void VioPipeline::Impl::Track(const TrackedFrame& frame, PipelineFrameOutput* out) {
  const Clock::time_point start = Clock::now();
  const double cpu_start = ThreadCpuMs();
  StatusOr<EstimatorFrameOutput> result = estimator->AddFrame(frame, imu);
  out->times.estimator_ms = MsSince(start);
  out->times.estimator_cpu_ms = ThreadCpuMs() - cpu_start;
  CopyInitState(out);
  if (estimator->status() == EstimatorStatus::kFailed) {
    RecoverFromFailure(frame, out);
    return;
  }
  if (!result.ok()) {
    Reject("estimator: " + result.status().message(), out);
    return;
  }
  out->stage = PipelineStage::kTracking;
  out->estimate = std::move(result).value();
  last_estimate = out->estimate;
  CountBridgedGaps(out->estimate->t_imu);
}

void VioPipeline::Impl::RecoverFromFailure(const TrackedFrame& frame, PipelineFrameOutput* out) {
  out->stage = PipelineStage::kReset;
  out->estimator_failure = estimator->failure();
  out->message = estimator->failure_message().empty() ? ToString(estimator->failure()) : estimator->failure_message();
  LOG(WARNING) << "estimator failed at t_cam = " << SecondsText(frame.t) << " s (" << out->message
               << "); re-initializing";
  ++stats.resets;
  tracking = false;
  open_gaps.clear();
  if (options.recovery.continue_world_frame && last_estimate) StartCarrying(*last_estimate);
  last_estimate.reset();
  estimator->Reset();
  RestartInitializer();
  // A failed camera-0 frame is the new initializer's first.
  if (frame.camera != 0) return;
  const Clock::time_point start = Clock::now();
  if (carried) CarryTo(frame);
  if (initializer.AddFrame(frame, imu).ok()) recent_frames.push_back(frame);
  out->times.initializer_ms = MsSince(start);
}

void VioPipeline::Impl::RestartInitializer() {
  initializer.Reset();
  recent_frames.clear();
}

void VioPipeline::Impl::Reject(const std::string& message, PipelineFrameOutput* out) {
  out->stage = PipelineStage::kRejected;
  out->message = message;
  ++stats.frames_rejected;
  LOG(WARNING) << "frame at t_cam = " << SecondsText(out->t_cam) << " s dropped: " << message;
}

void VioPipeline::Impl::CopyInitState(PipelineFrameOutput* out) const {
  const InitResult& result = initializer.result();
  out->init_status = result.status;
  out->init_reason = result.reason;
}

void VioPipeline::Impl::TrimImu() {
  // The oldest camera time the buffer may still serve: a frame kept for the hand-over, a queued
  // frame, the last tracked frame (gyro prediction), or what the newest sample could release.
  // Per camera, as its td guess differs. While tracking, td is the estimator's, within the
  // initializer's bound of the guess.
  double needed_from = std::numeric_limits<double>::infinity();
  for (int camera = 0; camera < num_cameras(); ++camera) {
    const double td = sensors.cameras[camera].td;
    double oldest_t_cam = imu.back().t - td;
    if (last_tracked_t[camera]) oldest_t_cam = std::min(oldest_t_cam, *last_tracked_t[camera]);
    for (const Pending& p : queue) {
      if (p.camera == camera) {
        oldest_t_cam = std::min(oldest_t_cam, p.t);
        break;
      }
    }
    if (camera == 0 && !recent_frames.empty()) oldest_t_cam = std::min(oldest_t_cam, recent_frames.front().t);
    needed_from = std::min(needed_from, ImuNeededFrom(oldest_t_cam, td, options.initializer.gyro.max_abs_td_s));
  }
  imu.TrimBefore(needed_from);
}

void VioPipeline::Impl::TrimRecentFrames() {
  // The initializer's window spans at most max_keyframes keyframes, consecutive ones at most
  // max_interval_s apart (one more interval for the frame that closes the last one).
  const KeyframeOptions& k = options.initializer.keyframes;
  const double span = (k.max_keyframes + 1) * k.max_interval_s;
  while (!recent_frames.empty() && recent_frames.front().t < recent_frames.back().t - span) recent_frames.pop_front();
}

void VioPipeline::Impl::NoteImuGap(const ImuSample& sample) {
  const double gap = sample.t - imu.back().t;
  if (!(gap > options.backend.estimator.max_imu_gap_s)) return;
  ++stats.imu_gaps;
  stats.longest_imu_gap_s = std::max(stats.longest_imu_gap_s, gap);
  LOG(WARNING) << "IMU gap of " << SecondsText(gap) << " s before the sample at t = " << SecondsText(sample.t) << " s"
               << (tracking && gap <= options.backend.estimator.max_bridged_imu_gap_s ? " (bridged)" : "");
  if (tracking) open_gaps.emplace_back(imu.back().t, sample.t);
}

void VioPipeline::Impl::CountBridgedGaps(double t_imu) {
  while (!open_gaps.empty() && open_gaps.front().second <= t_imu) {
    ++stats.imu_gaps_bridged;
    open_gaps.pop_front();
  }
}

void VioPipeline::Impl::NoteSilentCameras(double t_imu) {
  for (int camera = 0; camera < num_cameras(); ++camera) {
    const std::optional<double>& heard = last_heard_imu_t[camera];
    if (!heard) continue;  // no camera has sent yet
    CameraStats& c = stats.cameras[camera];
    const double silence = t_imu - *heard;
    c.longest_silence_s = std::max(c.longest_silence_s, silence);
    if (c.silent || !(silence > kSilentCameraPeriods / sensors.cameras[camera].rate_hz)) continue;
    c.silent = true;
    ++c.silences;
    LOG(WARNING) << sensors.cameras[camera].name << " is silent: no frame for " << SecondsText(silence)
                 << " s of IMU (at t_imu = " << SecondsText(t_imu) << " s)";
  }
}

void VioPipeline::Impl::NoteCameraHeard(int camera, double t_cam) {
  const double t_imu = CameraToImuTime(t_cam, sensors.cameras[camera].td);
  CameraStats& c = stats.cameras[camera];
  if (last_heard_imu_t[camera]) c.longest_silence_s = std::max(c.longest_silence_s, t_imu - *last_heard_imu_t[camera]);
  if (c.silent) {
    LOG(INFO) << sensors.cameras[camera].name << " sends again at t_cam = " << SecondsText(t_cam) << " s";
  }
  c.silent = false;
  last_heard_imu_t[camera] = std::max(t_imu, last_heard_imu_t[camera].value_or(t_imu));
  // The cameras that have not sent yet are silent from the first frame of any camera on.
  for (std::optional<double>& heard : last_heard_imu_t) {
    if (!heard) heard = t_imu;
  }
}

void VioPipeline::Impl::StartCarrying(const EstimatorFrameOutput& last_good) {
  Carried c;
  c.failed_t_imu = last_good.t_imu;
  c.t_imu = last_good.t_imu;
  c.state.q_w_b = last_good.T_w_b.q();
  c.state.p_w_b = last_good.T_w_b.p();
  c.state.v_w_b = last_good.v_w_b;
  c.bg = last_good.bg;
  c.ba = last_good.ba;
  c.td = last_good.camera0().td;
  carried = std::move(c);
}

void VioPipeline::Impl::CarryTo(const TrackedFrame& frame) {
  Carried& c = *carried;
  const double t1 = CameraToImuTime(frame.t, c.td);
  if (c.stopped || t1 <= c.t_imu) return;
  // The states carried so far stay usable for the alignment; later frames get none.
  const auto stop = [&](const std::string& why) {
    LOG(WARNING) << "the last good state (t_imu = " << SecondsText(c.failed_t_imu)
                 << " s) is carried no further: " << why;
    c.stopped = true;
  };
  if (t1 - c.failed_t_imu > options.recovery.max_carry_s) return stop("max_carry_s reached");
  if (!imu.Covers(c.t_imu) || !imu.Covers(t1)) {
    return stop("the IMU does not cover " + SecondsText(c.t_imu) + " to " + SecondsText(t1) + " s");
  }
  const StatusOr<ImuPreintegration> pre = ImuPreintegration::Create(
      imu.Slice(c.t_imu, t1), c.t_imu, t1, options.imu_noise_scale.Apply(sensors.imu_noise), c.bg, c.ba);
  if (!pre.ok()) return stop(pre.status().message());
  c.state = pre->Predict(c.state, c.bg, c.ba, GravityWorld());
  c.t_imu = t1;
  c.at_frames.push_back({frame.t, {t1, c.state}});
}

InitEstimate VioPipeline::Impl::ContinueWorldFrame(const InitEstimate& estimate, std::string* note) {
  const Carried& c = *carried;
  // The oldest keyframe with a carried state: the least dead reckoning since the last good state.
  for (const KeyframeState& keyframe : estimate.keyframes) {
    const auto at = std::find_if(c.at_frames.begin(), c.at_frames.end(), [&](const auto& entry) {
      return std::abs(entry.first - keyframe.t_cam) < kSameStampTolerance;
    });
    if (at == c.at_frames.end()) continue;
    const auto& [t_imu, state] = at->second;
    // The keyframe's state is at its own td's IMU time; the carried one moves there by its velocity.
    const double dt = CameraToImuTime(keyframe.t_cam, estimate.td) - t_imu;
    const Eigen::Vector3d p_old = state.p_w_b + state.v_w_b * dt;
    const double yaw = YawOf(state.q_w_b.toRotationMatrix() * keyframe.T_w_b.q().toRotationMatrix().transpose());
    const Eigen::Quaterniond q_old_new(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    const Pose T_old_new(q_old_new, p_old - q_old_new * keyframe.T_w_b.p());
    char text[256];
    std::snprintf(text, sizeof(text),
                  "continues the world frame of the state at t_imu = %.6f s: keyframe at t_cam = %.6f s aligned to "
                  "it after %.2f s of IMU dead reckoning (yaw %.2f deg, shift %.3f m)",
                  c.failed_t_imu, keyframe.t_cam, t_imu - c.failed_t_imu, yaw * 180.0 / M_PI, T_old_new.p().norm());
    *note = text;
    return TransformWorld(estimate, T_old_new);
  }
  *note = "";
  LOG(WARNING) << "no keyframe of the new estimate has a carried state (the oldest is more than max_carry_s after "
                  "the last good state); a new world frame starts";
  return estimate;
}

}  // namespace vio
