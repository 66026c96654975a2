#pragma once
// The frontend as a stage of its own, for StagingOptions::frontend_prediction_lag L >= 1: the
// frontend step of a frame (its camera's FeatureTracker seeded with the gyro rotation prior) no longer
// waits for the estimator's steps of the L frames before it, so that a second thread can run it
// meanwhile.
//
// What the stage reads from the backend is a PredictionBasis (gyro bias, each camera's extrinsic
// and td): the pipeline publishes one each time a frame leaves its queue (processed, or dropped by
// the queue bound), the first before any frame. Frames get ordinals in the order the pipeline
// accepts them (0, 1, ...); with lag L the frame of ordinal j reads the basis published after
// j - L frames left (L = 1: after frame j - 2, while frame j - 1 may still be in the estimator). Its
// prior integrates the stage's own copy of the IMU (the samples VioPipeline::AddImu accepts) from
// the camera's last tracked frame to the frame's exposure under that basis's td; the stage tracks
// a frame once that basis is there and the IMU reaches the exposure (PriorImuTime; not waited for
// when no prior is made, or once closed: end of data). A frame's prior thus depends on the data only,
// never on when the stage runs, and every accepted frame is tracked in acceptance order (a frame
// the pipeline drops later is tracked all the same and its result discarded): VioPipeline with its
// own stage (one thread) and vio::Runtime with the stage on a second thread give the same outputs.
//
// One camera: ordinals are then the pipeline's processing order too (stamps increase per camera).
// Not thread-safe; Track() touches only the trackers, so that a runner may call it outside the
// lock that guards the rest (vio::Runtime does).

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "vio/backend/pipeline_options.h"
#include "vio/core/calibration.h"
#include "vio/core/estimator_interface.h"
#include "vio/core/imu.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/status.h"
#include "vio/core/tracked_frame.h"
#include "vio/frontend/feature_tracker.h"

namespace vio {

struct PipelineSensors;

/// What the frontend's gyro prior reads from the backend's state.
struct PredictionBasis {
  /// False while no camera-IMU rotation is known (ExtrinsicMode::kUnknown before the first
  /// estimate): no prior then.
  bool rotation_known = true;
  /// Gyro bias: the newest estimate's, else the initializer's static prior, else zero.
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  /// Per camera (indexed as PipelineSensors::cameras): the newest estimate's extrinsic and td,
  /// else the sensors' guess.
  std::vector<CameraEstimate> cameras;
};

/// The gyro prior of `camera`'s frame at t_cam, its previous tracked frame at last_t: rotation of
/// this camera frame in the previous one from the IMU integrated with the basis's bias, mapped
/// through the basis's extrinsic and td; unset when the basis knows no rotation or the IMU does
/// not cover both exposures.
std::optional<Eigen::Quaterniond> PredictRotationFrom(const ImuBuffer& imu, const PredictionBasis& basis, int camera,
                                                      double last_t, double t_cam);

/// The IMU time the prior of `camera`'s frame at t_cam needs (its exposure under the basis's td);
/// unset when no prior is made (FrontendOptions::use_rotation_prediction off, or no rotation known).
std::optional<double> PriorImuTime(const FrontendOptions& options, const PredictionBasis& basis, int camera,
                                   double t_cam);

/// One tracker per camera of `sensors` (VioPipeline's and the stage's).
StatusOr<std::vector<FeatureTracker>> MakeTrackers(const FrontendOptions& options, const PipelineSensors& sensors);

/// Marks a frame of `camera` (of `num_cameras`) as such: the frame's and every feature's camera
/// index, and ids made unique across cameras (id * num_cameras + camera: increasing within a
/// camera as the tracker's, unchanged with one camera).
void TagCamera(int camera, int num_cameras, TrackedFrame* frame);

/// The frontend step's outcome for one frame.
struct FrontendResult {
  Status status = Status::Ok();       ///< The tracker's error (bad image, ...); frame unset then.
  std::optional<TrackedFrame> frame;  ///< Tagged with its camera (TagCamera).
  double frontend_ms = 0.0;           ///< Wall-clock time of FeatureTracker::Process.
  double frontend_cpu_ms = 0.0;       ///< CPU time of the same (the tracking thread's).
};

class FrontendStage {
 public:
  /// A frame taken for tracking, with its prior (Prepare), to Track then Finish.
  struct Job {
    int64_t ordinal = 0;
    int camera = 0;
    double t = 0.0;
    cv::Mat image;                        ///< Empty for a frame tracked elsewhere.
    std::optional<TrackedFrame> tracked;  ///< A frame tracked elsewhere: passes through.
    std::optional<Eigen::Quaterniond> prior;
  };

  /// Trackers of `sensors`' cameras; options.staging.frontend_prediction_lag is the lag L.
  static StatusOr<FrontendStage> Create(const PipelineOptions& options, const PipelineSensors& sensors);

  // --- Input, in the order VioPipeline takes the measurements ---
  /// A sample, refused (Status, nothing kept) exactly when VioPipeline::AddImu refuses it:
  /// non-finite, saturated (PipelineOptions::imu_range) or not after the previous one.
  Status AddImu(const ImuSample& sample);
  /// Whether VioPipeline (one camera) accepts a frame of `camera` at t_cam: a known camera, a
  /// finite stamp after that camera's previous accepted frame.
  bool Accepts(int camera, double t_cam) const;
  /// An accepted image (Accepts() held): its ordinal. The pixels are kept, not copied.
  int64_t AddImage(int camera, double t_cam, const cv::Mat& image);
  /// An accepted frame tracked elsewhere: its ordinal; it passes through (its stamp becomes the
  /// camera's last tracked one).
  int64_t AddTrackedFrame(const TrackedFrame& frame);
  /// The basis after one more frame left the pipeline's queue (the first call: before any).
  void PublishBasis(PredictionBasis basis);
  /// End of data: frames no longer wait for the IMU.
  void Close();
  /// The frame of `ordinal` will not be taken (dropped by the pipeline): its result is discarded.
  void Discard(int64_t ordinal);

  // --- Work ---
  /// The oldest untracked frame can be tracked now: its basis is published, and the IMU reaches
  /// PriorImuTime (or no prior is made, or the stage is closed); a frame tracked elsewhere at once.
  bool Ready() const;
  /// Takes the oldest untracked frame with its prior; only when Ready().
  Job Prepare();
  /// The tracker step of `job`; touches only the trackers.
  FrontendResult Track(const Job& job);
  /// Keeps the result for TakeResult (unless discarded); a tracked frame becomes its camera's last.
  void Finish(const Job& job, FrontendResult result);
  /// Prepare, Track and Finish while Ready(): the one-thread runner.
  void RunReady();
  /// The result of `ordinal`, once Finish()ed (removed from the stage); unset before.
  std::optional<FrontendResult> TakeResult(int64_t ordinal);

  /// Frames accepted so far (the next ordinal).
  int64_t frames_added() const { return next_ordinal_; }
  /// Frames accepted and not yet taken by Prepare (or skipped).
  int waiting() const { return static_cast<int>(waiting_.size()); }
  /// Images accepted and not yet taken by Prepare.
  int untracked_images() const;

  /// Whether a newer image of the oldest untracked frame's camera waits (the real-time skip).
  bool NewerImageWaits() const;
  /// The oldest untracked frame is skipped: its result is the error `reason`, its tracker does
  /// not see it (a real-time skip or a queue-bound drop: the outputs then differ from one thread's).
  void SkipOldest(const std::string& reason);
  bool closed() const { return closed_; }

 private:
  FrontendStage(const PipelineOptions& options, const PipelineSensors& sensors, std::vector<FeatureTracker> trackers);
  const PredictionBasis* BasisFor(int64_t ordinal) const;
  void TrimImu();

  FrontendOptions frontend_options_;
  ImuRange imu_range_;
  int lag_ = 1;
  double max_abs_td_s_ = 0.0;
  std::vector<double> td_guess_;  ///< Per camera: the sensors' td.
  std::vector<FeatureTracker> trackers_;
  ImuBuffer imu_;
  /// Frames accepted, not yet taken by Prepare, in ordinal order.
  std::deque<Job> waiting_;
  int64_t next_ordinal_ = 0;
  /// bases_[k] is the basis after bases_first_ + k frames left.
  std::deque<PredictionBasis> bases_;
  int64_t bases_first_ = 0;
  /// Per camera: stamp of the last accepted frame and of the last tracked one.
  std::vector<std::optional<double>> last_accepted_t_;
  std::vector<std::optional<double>> last_tracked_t_;
  std::map<int64_t, FrontendResult> results_;
  std::vector<int64_t> discarded_;
  bool closed_ = false;
};

}  // namespace vio
