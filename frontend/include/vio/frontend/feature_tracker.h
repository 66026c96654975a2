#pragma once
// Per-camera sparse feature tracking: Shi-Tomasi corners on a grid with a minimum-distance mask,
// pyramidal Lucas-Kanade with a forward-backward check, and RANSAC on the fundamental matrix in
// undistorted normalized coordinates.
//
// One FeatureTracker per camera. It holds no threads and no shared state, so each camera's
// tracker may run on its own thread; a single tracker is not thread-safe.
//
// Bad input policy:
//   * empty image, wrong size, not 8-bit single-channel, non-finite time, or a time not after the
//     previous accepted frame: Process returns an error and the tracker state is unchanged
//     (the frame is dropped; the next good frame continues the tracks).
//   * a gap larger than FrontendOptions::max_frame_gap_s: the tracks are reset (all features get
//     new ids) and FrameStats::reset is set.

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "vio/core/camera.h"
#include "vio/core/status.h"
#include "vio/core/tracked_frame.h"
#include "vio/frontend/affine_alignment.h"
#include "vio/frontend/corner_response.h"
#include "vio/frontend/options.h"

namespace vio {

class FeatureTracker {
 public:
  /// Validates the options and the mask. `camera` is copied. `mask` (optional) is CV_8UC1 of the
  /// camera's size; zero pixels are never tracked into nor detected in.
  static StatusOr<FeatureTracker> Create(const FrontendOptions& options, const CameraModel& camera,
                                         const cv::Mat& mask = cv::Mat());

  FeatureTracker(FeatureTracker&&) = default;
  FeatureTracker& operator=(FeatureTracker&&) = default;
  FeatureTracker(const FeatureTracker&) = delete;
  FeatureTracker& operator=(const FeatureTracker&) = delete;

  /// Tracks the features of the previous frame into `image` (CV_8UC1, camera size, taken at
  /// camera time `t` in seconds) and tops them up with new corners.
  /// `R_prev_curr` (optional): rotation of the current camera frame in the previous one
  /// (p_prev = R_prev_curr * p_curr), e.g. from integrated gyro and R_c_b; it seeds LK.
  StatusOr<TrackedFrame> Process(double t, const cv::Mat& image,
                                 const std::optional<Eigen::Quaterniond>& R_prev_curr = std::nullopt);

  /// Drops all tracks; the next frame starts fresh (ids keep increasing).
  void Reset();

  const FrontendOptions& options() const { return options_; }
  const CameraModel& camera() const { return *camera_; }
  /// Mean focal length (pixels) used to convert pixel thresholds to normalized units.
  double focal_length_px() const { return focal_px_; }

 private:
  FeatureTracker(const FrontendOptions& options, std::unique_ptr<CameraModel> camera, cv::Mat mask);

  Status CheckInput(double t, const cv::Mat& image) const;
  void ClearTracks();
  bool Trackable(const cv::Point2f& p) const;
  void TrackPrevious(const std::optional<Eigen::Quaterniond>& R_prev_curr, FrameStats* stats);
  void PredictWithRotation(const Eigen::Quaterniond& R_prev_curr);
  /// Moves each tracked point to where its reference patch aligns (affine LK), re-anchoring
  /// references that are too distorted or failed to align. `image`: the current full resolution.
  void RefineWithReferences(const cv::Mat& image);
  /// Takes the reference patch of track i at its current position in `image`.
  void Reanchor(const cv::Mat& image, size_t i);
  void RejectWithRansac(FrameStats* stats);
  void RemoveCrowded(FrameStats* stats);
  /// `image`: full resolution (for sub-pixel refinement); `level_image`: detection level.
  int DetectNew(const cv::Mat& image, const cv::Mat& level_image);
  const cv::Mat& DetectionImage() const;
  /// Moves each point onto the corner nearby (cv::cornerSubPix) unless that is farther than
  /// max_shift_px (then no corner is near and the point stays).
  void SnapToCorners(const cv::Mat& image, float max_shift_px, std::vector<cv::Point2f>* pts);
  void CollectCandidates(const cv::Mat& level_image);
  int AcceptCandidates(int needed, int per_cell_quota);
  int CellOf(const cv::Point2f& p) const;
  /// Keeps the entries of all per-track arrays whose keep_ flag is set, preserving order.
  void Compact();
  void FillOutput(double dt, TrackedFrame* frame) const;

  FrontendOptions options_;
  std::unique_ptr<CameraModel> camera_;
  double focal_px_ = 1.0;
  cv::Mat mask_;  ///< 255 where features may live (user mask minus the border).
  cv::Ptr<cv::CLAHE> clahe_;

  std::optional<double> last_t_;
  FeatureId next_id_ = 0;

  // Tracks of the previous frame, then (after Process) of the current one; parallel arrays.
  std::vector<cv::Point2f> pts_;
  std::vector<Eigen::Vector2d> normalized_;
  std::vector<FeatureId> ids_;
  std::vector<int> lengths_;
  std::vector<cv::Point2f> prev_pts_;  ///< Previous pixel of each current track (for RANSAC).
  std::vector<Eigen::Vector2d> prev_normalized_;
  std::vector<unsigned char> is_new_;
  /// Reference patch of each track and where it lies now (used with affine_refinement).
  struct Reference {
    AffineTemplate patch;
    AffineWarp warp;
  };
  std::vector<Reference> references_;

  // Per-frame buffers, kept to avoid reallocation.
  cv::Mat work_image_;
  std::vector<cv::Mat> pyramid_prev_;
  std::vector<cv::Mat> pyramid_curr_;
  std::vector<cv::Point2f> tracked_pts_;
  std::vector<Eigen::Vector2d> tracked_normalized_;
  std::vector<cv::Point2f> ransac_prev_;
  std::vector<cv::Point2f> ransac_curr_;
  std::vector<unsigned char> ransac_inliers_;
  std::vector<cv::Point2f> new_pts_;
  std::vector<cv::Point2f> refined_pts_;
  std::vector<cv::Point2f> back_pts_;
  std::vector<unsigned char> status_;
  std::vector<unsigned char> back_status_;
  std::vector<unsigned char> keep_;
  std::vector<int> order_;
  double cell_width_ = 1.0;
  double cell_height_ = 1.0;
  cv::Mat occupancy_;
  MinEigenCornerResponse corner_response_;
  cv::Mat response_;
  struct Candidate {
    float response;
    int x;
    int y;
  };
  std::vector<Candidate> candidates_;
  // One detection-level row of CollectCandidates: which pixels are free, which are candidates.
  std::vector<unsigned char> free_row_;
  std::vector<unsigned char> peak_row_;
  std::vector<int> cell_counts_;
};

}  // namespace vio
