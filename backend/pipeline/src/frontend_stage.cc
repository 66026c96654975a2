#include "vio/backend/frontend_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <glog/logging.h>

#include "vio/backend/pipeline.h"
#include "vio/core/cpu_time.h"
#include "vio/core/time.h"

namespace vio {

std::optional<Eigen::Quaterniond> PredictRotationFrom(const ImuBuffer& imu, const PredictionBasis& basis, int camera,
                                                      double last_t, double t_cam) {
  if (!basis.rotation_known) return std::nullopt;
  const CameraEstimate& calibration = basis.cameras[camera];
  const double td = calibration.td;
  const std::optional<Eigen::Quaterniond> q_bprev_bcurr =
      imu.IntegrateRotation(CameraToImuTime(last_t, td), CameraToImuTime(t_cam, td), basis.bg);
  if (!q_bprev_bcurr) return std::nullopt;
  const Eigen::Quaterniond& q_b_c = calibration.T_b_c.q();
  return q_b_c.conjugate() * *q_bprev_bcurr * q_b_c;
}

std::optional<double> PriorImuTime(const FrontendOptions& options, const PredictionBasis& basis, int camera,
                                   double t_cam) {
  if (!options.use_rotation_prediction || !basis.rotation_known) return std::nullopt;
  return CameraToImuTime(t_cam, basis.cameras[camera].td);
}

StatusOr<std::vector<FeatureTracker>> MakeTrackers(const FrontendOptions& options, const PipelineSensors& sensors) {
  std::vector<FeatureTracker> trackers;
  for (size_t i = 0; i < sensors.cameras.size(); ++i) {
    StatusOr<std::unique_ptr<CameraModel>> camera = sensors.cameras[i].MakeModel();
    if (!camera.ok()) return camera.status();
    StatusOr<FeatureTracker> tracker = FeatureTracker::Create(options, **camera);
    if (!tracker.ok())
      return Status::Error("sensors.cameras[" + std::to_string(i) + "]: " + tracker.status().message());
    trackers.push_back(std::move(tracker).value());
  }
  return trackers;
}

void TagCamera(int camera, int num_cameras, TrackedFrame* frame) {
  frame->camera = camera;
  for (FeatureObservation& f : frame->features) {
    f.camera = camera;
    f.id = f.id * num_cameras + camera;
  }
}

StatusOr<FrontendStage> FrontendStage::Create(const PipelineOptions& options, const PipelineSensors& sensors) {
  if (Status s = options.Validate(); !s.ok()) return Status::Error("pipeline options: " + s.message());
  if (Status s = sensors.Validate(); !s.ok()) return s;
  StatusOr<std::vector<FeatureTracker>> trackers = MakeTrackers(options.frontend, sensors);
  if (!trackers.ok()) return trackers.status();
  return FrontendStage(options, sensors, std::move(trackers).value());
}

FrontendStage::FrontendStage(const PipelineOptions& options, const PipelineSensors& sensors,
                             std::vector<FeatureTracker> trackers)
    : frontend_options_(options.frontend),
      imu_range_(options.imu_range),
      lag_(options.staging.frontend_prediction_lag),
      max_abs_td_s_(options.initializer.gyro.max_abs_td_s),
      trackers_(std::move(trackers)),
      last_accepted_t_(sensors.cameras.size()),
      last_tracked_t_(sensors.cameras.size()) {
  for (const CameraCalibration& c : sensors.cameras) td_guess_.push_back(c.td);
}

Status FrontendStage::AddImu(const ImuSample& sample) {
  // VioPipeline::AddImu's checks, in its order (the same Status for the same sample).
  const bool finite = std::isfinite(sample.t) && sample.gyro.allFinite() && sample.accel.allFinite();
  if (finite) {
    if (Status s = imu_range_.Check(sample); !s.ok()) return s;
  }
  if (Status s = imu_.Add(sample); !s.ok()) return s;
  TrimImu();
  return Status::Ok();
}

bool FrontendStage::Accepts(int camera, double t_cam) const {
  if (camera < 0 || camera >= static_cast<int>(trackers_.size()) || !std::isfinite(t_cam)) return false;
  const std::optional<double>& last = last_accepted_t_[camera];
  return !last || t_cam > *last;
}

int64_t FrontendStage::AddImage(int camera, double t_cam, const cv::Mat& image) {
  Job job;
  job.ordinal = next_ordinal_++;
  job.camera = camera;
  job.t = t_cam;
  job.image = image;
  last_accepted_t_[camera] = t_cam;
  waiting_.push_back(std::move(job));
  return waiting_.back().ordinal;
}

int64_t FrontendStage::AddTrackedFrame(const TrackedFrame& frame) {
  Job job;
  job.ordinal = next_ordinal_++;
  job.camera = frame.camera;
  job.t = frame.t;
  job.tracked = frame;
  last_accepted_t_[frame.camera] = frame.t;
  waiting_.push_back(std::move(job));
  return waiting_.back().ordinal;
}

void FrontendStage::PublishBasis(PredictionBasis basis) {
  bases_.push_back(std::move(basis));
  // The oldest frame still to track reads the basis of index (its ordinal - lag); none older.
  const int64_t oldest_needed =
      (waiting_.empty() ? next_ordinal_ : waiting_.front().ordinal) - static_cast<int64_t>(lag_);
  while (bases_.size() > 1 && bases_first_ < oldest_needed) {
    bases_.pop_front();
    ++bases_first_;
  }
}

void FrontendStage::Close() { closed_ = true; }

void FrontendStage::Discard(int64_t ordinal) {
  if (results_.erase(ordinal) == 0) discarded_.push_back(ordinal);
}

const PredictionBasis* FrontendStage::BasisFor(int64_t ordinal) const {
  const int64_t index = std::max<int64_t>(0, ordinal - lag_);
  if (index < bases_first_ || index >= bases_first_ + static_cast<int64_t>(bases_.size())) return nullptr;
  return &bases_[static_cast<size_t>(index - bases_first_)];
}

bool FrontendStage::Ready() const {
  if (waiting_.empty()) return false;
  const Job& job = waiting_.front();
  if (job.tracked) return true;
  // Its basis first, even when closed: the prior must not depend on when the stage runs.
  const PredictionBasis* basis = BasisFor(job.ordinal);
  if (basis == nullptr) return false;
  if (closed_ || !last_tracked_t_[job.camera]) return true;  // end of data, or no prior
  const std::optional<double> needed = PriorImuTime(frontend_options_, *basis, job.camera, job.t);
  return !needed || (!imu_.empty() && imu_.back().t >= *needed);
}

FrontendStage::Job FrontendStage::Prepare() {
  CHECK(Ready());
  Job job = std::move(waiting_.front());
  waiting_.pop_front();
  if (job.tracked) return job;
  const std::optional<double>& last_t = last_tracked_t_[job.camera];
  if (frontend_options_.use_rotation_prediction && last_t) {
    job.prior = PredictRotationFrom(imu_, *BasisFor(job.ordinal), job.camera, *last_t, job.t);
  }
  return job;
}

FrontendResult FrontendStage::Track(const Job& job) {
  FrontendResult result;
  if (job.tracked) {
    result.frame = job.tracked;
    return result;
  }
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = ThreadCpuMs();
  StatusOr<TrackedFrame> tracked = trackers_[job.camera].Process(job.t, job.image, job.prior);
  result.frontend_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  result.frontend_cpu_ms = ThreadCpuMs() - cpu_start;
  if (tracked.ok()) {
    TagCamera(job.camera, static_cast<int>(trackers_.size()), &*tracked);
    result.frame = std::move(tracked).value();
  } else {
    result.status = tracked.status();
  }
  return result;
}

void FrontendStage::Finish(const Job& job, FrontendResult result) {
  if (result.frame) last_tracked_t_[job.camera] = job.t;
  const auto discarded = std::find(discarded_.begin(), discarded_.end(), job.ordinal);
  if (discarded != discarded_.end()) {
    discarded_.erase(discarded);
    return;
  }
  results_.emplace(job.ordinal, std::move(result));
}

void FrontendStage::RunReady() {
  while (Ready()) {
    Job job = Prepare();
    FrontendResult result = Track(job);
    Finish(job, std::move(result));
  }
}

std::optional<FrontendResult> FrontendStage::TakeResult(int64_t ordinal) {
  const auto it = results_.find(ordinal);
  if (it == results_.end()) return std::nullopt;
  FrontendResult result = std::move(it->second);
  results_.erase(it);
  return result;
}

int FrontendStage::untracked_images() const {
  return static_cast<int>(std::count_if(waiting_.begin(), waiting_.end(), [](const Job& j) { return !j.tracked; }));
}

bool FrontendStage::NewerImageWaits() const {
  if (waiting_.empty() || waiting_.front().tracked) return false;
  const int camera = waiting_.front().camera;
  return std::any_of(std::next(waiting_.begin()), waiting_.end(),
                     [camera](const Job& j) { return j.camera == camera && !j.tracked; });
}

void FrontendStage::SkipOldest(const std::string& reason) {
  if (waiting_.empty()) return;
  Job job = std::move(waiting_.front());
  waiting_.pop_front();
  FrontendResult result;
  result.status = Status::Error(reason);
  Finish(job, std::move(result));
}

void FrontendStage::TrimImu() {
  // The oldest exposure a prior may still need, per camera: its last tracked frame's, or its
  // oldest waiting frame's, within the initializer's td bound of the guess.
  double needed_from = std::numeric_limits<double>::infinity();
  for (size_t camera = 0; camera < trackers_.size(); ++camera) {
    double oldest_t_cam = imu_.back().t - td_guess_[camera];
    if (last_tracked_t_[camera]) oldest_t_cam = std::min(oldest_t_cam, *last_tracked_t_[camera]);
    for (const Job& job : waiting_) {
      if (job.camera == static_cast<int>(camera)) {
        oldest_t_cam = std::min(oldest_t_cam, job.t);
        break;
      }
    }
    needed_from = std::min(needed_from, ImuNeededFrom(oldest_t_cam, td_guess_[camera], max_abs_td_s_));
  }
  imu_.TrimBefore(needed_from);
}

}  // namespace vio
