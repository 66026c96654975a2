#pragma once
// The VIO pipeline: one feature tracker per camera -> staged initializer (camera 0) -> estimator
// (any vio::Estimator: the sliding window or the MSCKF, PipelineOptions::estimator), with
// re-initialization after an estimator failure.
//
// Data flow. IMU samples (IMU clock, strictly increasing) and frames (each camera's clock, strictly
// increasing per camera: images through AddImage, or already tracked frames through
// AddTrackedFrame) may arrive in any interleaving. A frame waits in a bounded queue, ordered by
// (stamp, camera) over all cameras, until the IMU covers its exposure (for its own camera's td):
//   * before initialization: t_cam + td_guess + InitializerOptions::gyro.max_abs_td_s when the time
//     offset is estimated (the exposure may lie anywhere within the initializer's |td| bound), and
//     t_cam + td_guess when it is fixed;
//   * while tracking: Estimator::RequiredImuTime(camera, t_cam).
// Queued frames are then processed in that order, synchronously, inside AddImu / AddImage /
// AddTrackedFrame: an image goes through its camera's frontend step (TrackImage with
// RotationPrior), every tracked frame through the backend step; the estimator thus receives the
// frames of all cameras in stamp order, each TrackedFrame naming its camera. A frame that arrives
// after a later one (of any camera) was processed is refused. Flush() processes what is left at
// the end of the data.
//
// Cameras. Camera 0 is the base camera: the initializer reads its frames only; frames of other
// cameras before the hand-over are tracked (their tracks continue) and reported as kInitializing.
// Feature ids are unique across cameras: the pipeline's trackers' ids become id * num_cameras +
// camera (unchanged with one camera); frames given to AddTrackedFrame must already be so.
//
// Stages. Frames go to the Initializer until it succeeds; the recent tracked frames are kept so
// that the estimator starts from the initializer's window (Estimator::Start). Then
// frames go to the estimator. When the estimator fails (its named EstimatorFailure is logged), the
// estimator and the initializer are reset and initialization starts over from the failed frame.
// With RecoveryOptions::continue_world_frame (the default) the new estimate continues in the
// previous world frame: the last good state (the estimator's output before the failing frame) is
// carried forward with the IMU to every frame the new initializer sees; at the hand-over the new
// estimate is moved by the yaw about gravity and the translation that put its oldest carried
// keyframe on the carried state there (the carried state is moved to that keyframe's IMU time by
// its velocity over the few ms of td change). Roll and pitch need no alignment: gravity fixes both.
// Without it (or after RecoveryOptions::max_carry_s) the world frame is the new initializer's.
// An initializer that gives up (InitStatus::kFailed, only with
// ConvergenceOptions::max_data_time_s > 0) is restarted likewise.
//
// IMU gaps: the estimator bridges gaps up to EstimatorOptions::max_bridged_imu_gap_s (vision
// carrying the state across, see vio/backend/options.h); the pipeline counts them (PipelineStats).
// Samples are refused when non-finite, not after the previous one, or saturated (ImuRange).
//
// Staging (StagingOptions::frontend_prediction_lag L >= 1, one camera; vio/backend/frontend_stage.h):
// the frontend step of a frame reads the estimate left L frames before the previous one, runs
// in a FrontendStage (the pipeline's own, or another thread's through SetExternalFrontend) as soon
// as that estimate and the IMU it needs are there, and a frame is processed only once the IMU also
// reaches its exposure under that estimate's td (and every earlier frame's). After an estimator
// failure at frame k, frame k + 1 keeps its frontend step, whose prior came from the estimate
// before the failure (the last good state, which the recovery carries on as well): the prior only
// seeds KLT, and either runner does the same.
//
// Every processed or dropped frame yields one PipelineFrameOutput, collected by TakeOutputs().
// No threads, no I/O, no globals: the caller owns the loop (a driver thread or a dataset reader).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "vio/backend/frontend_stage.h"
#include "vio/backend/pipeline_options.h"
#include "vio/core/calibration.h"
#include "vio/core/estimator_interface.h"
#include "vio/core/imu.h"
#include "vio/core/status.h"
#include "vio/frontend/feature_tracker.h"
#include "vio/initializer/initializer.h"

namespace vio {

/// What the pipeline is told about the sensors (e.g. a dataset's sensor.yaml files).
struct PipelineSensors {
  /// The rig's cameras, indexed as FeatureObservation::camera; camera 0 is the base camera, the
  /// only one the initializer reads. Intrinsics are used as given; T_b_c and td are guesses:
  /// InitializerOptions' extrinsic_mode and td_mode decide whether camera 0's are fixed, refined
  /// from, or ignored. The estimator reads as many as it can (Estimator::max_cameras(); the
  /// sliding window is monocular): Create() refuses more.
  std::vector<CameraCalibration> cameras;
  ImuNoise imu_noise;

  /// At least one camera, each with a valid model, finite pose and td; noise densities valid;
  /// names the failing field.
  Status Validate() const;

  /// Camera 0, the base camera.
  const CameraCalibration& camera0() const { return cameras.front(); }
};

enum class PipelineStage {
  kInitializing,  ///< The frame went to the initializer (see init_status; kSucceeded at hand-over).
  kTracking,      ///< The estimator processed the frame (estimate set).
  kReset,         ///< The estimator failed at this frame; estimator and initializer were reset.
  kRejected,      ///< The frame was dropped: bad image, frontend or estimator rejection, queue overflow.
};
/// "initializing" / "tracking" / "reset" / "rejected".
std::string ToString(PipelineStage stage);

/// Time spent on one frame (milliseconds): wall clock, and the processing thread's CPU time
/// (vio/core/cpu_time.h), which other processes sharing the core do not inflate.
struct PipelineTimes {
  /// FeatureTracker::Process (0 for AddTrackedFrame input). With frontend_prediction_lag >= 1 it
  /// ran in the FrontendStage (perhaps on another thread); total_ms and total_cpu_ms include it.
  double frontend_ms = 0.0;
  double initializer_ms = 0.0;    ///< Initializer::AddFrame, and the hand-over to the estimator.
  double estimator_ms = 0.0;      ///< Estimator::AddFrame (or Start at hand-over).
  double total_ms = 0.0;          ///< The whole frame, bookkeeping included.
  double frontend_cpu_ms = 0.0;   ///< CPU time of frontend_ms.
  double estimator_cpu_ms = 0.0;  ///< CPU time of estimator_ms while tracking (0 at hand-over).
  double total_cpu_ms = 0.0;      ///< CPU time of total_ms.
};

/// The outcome of one frame.
struct PipelineFrameOutput {
  int camera = 0;      ///< The frame's camera (index into PipelineSensors::cameras).
  double t_cam = 0.0;  ///< Camera-clock stamp (s).
  PipelineStage stage = PipelineStage::kInitializing;
  int num_features = 0;  ///< Tracked features in the frame.
  /// The state at this frame: the estimator's while tracking; at hand-over, the initializer's
  /// estimate of the newest keyframe (this frame) with zero solver figures. Unset otherwise.
  std::optional<EstimatorFrameOutput> estimate;
  /// The initializer's state after this frame (the last one it had while tracking).
  InitStatus init_status = InitStatus::kWaitingForData;
  InitFailure init_reason = InitFailure::kNone;
  /// kReset: why the estimator failed (kNone otherwise).
  EstimatorFailure estimator_failure = EstimatorFailure::kNone;
  /// What happened, in words: the initializer's message, the failure or the rejection reason.
  std::string message;
  PipelineTimes times;
};

/// Per-camera input faults (PipelineStats::cameras). A camera is silent once the IMU has run on
/// for VioPipeline::kSilentCameraPeriods of its frame period (CameraCalibration::rate_hz) past its
/// last frame's IMU time (stamp + its td guess), or past the first frame of any camera when it
/// never sent; its next frame ends the silence.
struct CameraStats {
  int frames_received = 0;  ///< Accepted into the queue.
  /// Refused: stamp not after the camera's previous frame, or arrived after a later frame of any
  /// camera was processed.
  int frames_out_of_order = 0;
  int silences = 0;                ///< Times the camera fell silent.
  bool silent = false;             ///< Silent now.
  double longest_silence_s = 0.0;  ///< Longest silence so far (IMU time), the current one included.
};

/// Counts since Create().
struct PipelineStats {
  int frames_received = 0;
  int frames_rejected = 0;
  int initializations = 0;       ///< Hand-overs to the estimator.
  int resets = 0;                ///< Estimator failures followed by re-initialization.
  int initializer_restarts = 0;  ///< Initializer gave up (kFailed) or the hand-over failed.
  int imu_rejected = 0;          ///< Samples refused, all reasons (the three below).
  int imu_rejected_non_finite = 0;
  int imu_rejected_out_of_order = 0;  ///< Not after the previous sample (duplicates included).
  int imu_rejected_saturated = 0;     ///< At or beyond PipelineOptions::imu_range.
  int imu_gaps = 0;                   ///< Sample intervals longer than EstimatorOptions::max_imu_gap_s.
  int imu_gaps_bridged = 0;           ///< Gaps while tracking that the estimator took without failing.
  double longest_imu_gap_s = 0.0;
  /// Re-initializations whose estimate continued the previous world frame (RecoveryOptions).
  int world_frame_continuations = 0;
  std::vector<CameraStats> cameras;  ///< Indexed as PipelineSensors::cameras.
};

/// Where the frontend step runs when not in the pipeline (SetExternalFrontend): vio::Runtime's
/// frontend thread over its FrontendStage. Called on the pipeline's thread.
class FrontendLink {
 public:
  virtual ~FrontendLink() = default;
  /// FrontendStage::PublishBasis: the basis after one more frame left the queue.
  virtual void PublishBasis(const PredictionBasis& basis) = 0;
  /// The frontend result of the frame of `ordinal` (blocks until it is made).
  virtual FrontendResult Take(int64_t ordinal) = 0;
  /// FrontendStage::Discard.
  virtual void Discard(int64_t ordinal) = 0;
};

class VioPipeline {
 public:
  /// Frames waiting for IMU beyond this count are dropped, oldest first (3.2 s at 20 Hz).
  static constexpr int kMaxQueuedFrames = 64;
  /// A camera is silent after this many of its frame periods without a frame (CameraStats).
  static constexpr double kSilentCameraPeriods = 10.0;

  /// The estimator PipelineOptions::estimator names, made from `sensors` (every camera).
  static StatusOr<VioPipeline> Create(const PipelineOptions& options, const PipelineSensors& sensors);
  /// With an estimator the caller made (another backend, a test's); it must read at least as many
  /// cameras as `sensors` holds (Estimator::max_cameras()). PipelineOptions::estimator is ignored.
  static StatusOr<VioPipeline> Create(const PipelineOptions& options, const PipelineSensors& sensors,
                                      std::unique_ptr<Estimator> estimator);

  VioPipeline(VioPipeline&&) noexcept;
  VioPipeline& operator=(VioPipeline&&) noexcept;
  ~VioPipeline();

  /// A sample in strictly increasing IMU time; a non-finite or out-of-order one is rejected with
  /// a Status and changes nothing. Processes the frames this sample releases. Should the stage it
  /// goes to (initializer or estimator) refuse an accepted sample, that stage's Status is logged
  /// and returned.
  Status AddImu(const ImuSample& sample);
  /// An 8-bit grey image of `camera` stamped `t_cam` (that camera's clock, s); the pixels are
  /// copied. An unknown camera, a non-finite or (for that camera) non-increasing stamp, or one
  /// before a frame already processed is rejected with a Status; image content is checked by the
  /// tracker when the frame is processed (a bad image gives a kRejected output).
  Status AddImage(int camera, double t_cam, const cv::Mat& image);
  /// Camera 0's image.
  Status AddImage(double t_cam, const cv::Mat& image);
  /// A frame already tracked (undistorted normalized coordinates, ids stable across frames and
  /// unique across cameras, every FeatureObservation::camera equal to TrackedFrame::camera), e.g.
  /// from a simulator or another tracker; same time rules as AddImage.
  Status AddTrackedFrame(const TrackedFrame& frame);
  /// End of data: processes every queued frame with the IMU there is.
  void Flush();

  /// frontend_prediction_lag >= 1 only, before any measurement: frames come as AddExternalFrame and
  /// their frontend step runs elsewhere: `link` (which must outlive the pipeline) gets the bases
  /// (the first at once) and gives the results. The other side's FrontendStage must be fed the
  /// same IMU samples and frames in the same order (vio::Runtime does).
  Status SetExternalFrontend(FrontendLink* link);
  /// A frame of `camera` at t_cam whose frontend step runs at the link (its image or tracked
  /// frame went to the other side's FrontendStage); the same time rules as AddImage.
  Status AddExternalFrame(int camera, double t_cam);

  // The stage boundary. AddImage runs both steps in order on the caller's thread, the deterministic
  // runner; a threaded runner (issues 9, 10) calls them apart. Neither is thread-safe.
  /// The frontend step alone: `camera`'s tracker on `image` (camera clock t_cam), seeded by
  /// `R_prev_curr` (rotation of this camera frame in the previous one: RotationPrior(camera,
  /// t_cam), or unset). The tracker advances; the frame (camera and ids set as AddTrackedFrame
  /// wants them) does not enter the backend until AddTrackedFrame.
  StatusOr<TrackedFrame> TrackImage(int camera, double t_cam, const cv::Mat& image,
                                    const std::optional<Eigen::Quaterniond>& R_prev_curr);
  /// Camera 0's frontend step.
  StatusOr<TrackedFrame> TrackImage(double t_cam, const cv::Mat& image,
                                    const std::optional<Eigen::Quaterniond>& R_prev_curr);
  /// The frontend's gyro prior for `camera` at t_cam: the IMU integrated since that camera's last
  /// tracked frame with the newest gyro bias and that camera's newest extrinsic and td; unset for
  /// an unknown camera, before the IMU covers t_cam, while no camera-IMU rotation is known
  /// (ExtrinsicMode::kUnknown before the first estimate), or when disabled by
  /// FrontendOptions::use_rotation_prediction.
  std::optional<Eigen::Quaterniond> RotationPrior(int camera, double t_cam) const;
  /// Camera 0's gyro prior.
  std::optional<Eigen::Quaterniond> RotationPrior(double t_cam) const;

  /// Outputs of the frames processed since the last call, in order. The caller drains them.
  std::vector<PipelineFrameOutput> TakeOutputs();

  bool tracking() const;
  /// The newest state propagated with the IMU to the latest sample (unset unless tracking).
  const std::optional<PropagatedState>& propagated() const;
  /// The initializer's current result (after a hand-over: the result that handed over).
  const InitResult& init_result() const;
  const PipelineStats& stats() const;

 private:
  struct Impl;
  explicit VioPipeline(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vio
