#include "vio/frontend/feature_tracker.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <utility>

#include <opencv2/calib3d.hpp>
#include <opencv2/video/tracking.hpp>

namespace vio {
namespace {

constexpr int kMinPointsForFundamental = 8;
/// Half-size of the cornerSubPix window: 7x7 pixels, small enough not to slide onto a neighbour.
constexpr int kSubpixelHalfWindow = 3;
/// The affine refinement may move a KLT position by at most this (pixels): KLT is accurate to a
/// fraction of a pixel per frame, so a larger correction means the reference patch no longer
/// matches what KLT follows (occlusion, a wrong local minimum) and is not trusted.
/// Iteration limits of that alignment: started from KLT and the previous shape it needs 2-4
/// Gauss-Newton steps; the step threshold is on the patch centre (pixels).
constexpr int kAffineMaxIterations = 10;
constexpr double kAffineConvergenceEpsPx = 0.02;
constexpr double kMaxAffineCorrectionPx = 0.5;

std::string TimeText(double t) {
  std::ostringstream out;
  out.precision(17);
  out << t;
  return out.str();
}

cv::Point2f ToCv(const Eigen::Vector2d& v) { return {static_cast<float>(v.x()), static_cast<float>(v.y())}; }
Eigen::Vector2d ToEigen(const cv::Point2f& p) { return {p.x, p.y}; }

}  // namespace

StatusOr<FeatureTracker> FeatureTracker::Create(const FrontendOptions& options, const CameraModel& camera,
                                                const cv::Mat& mask) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (camera.num_params() < 4 || !(camera.params()[0] > 0.0) || !(camera.params()[1] > 0.0)) {
    return Status::Error("FeatureTracker::Create: camera needs positive fx, fy as its first parameters");
  }
  cv::Mat valid(camera.height(), camera.width(), CV_8UC1, cv::Scalar(255));
  if (!mask.empty()) {
    if (mask.type() != CV_8UC1 || mask.cols != camera.width() || mask.rows != camera.height()) {
      return Status::Error("FeatureTracker::Create: mask must be CV_8UC1 of size " + std::to_string(camera.width()) +
                           "x" + std::to_string(camera.height()) + ", got " + cv::typeToString(mask.type()) + " " +
                           std::to_string(mask.cols) + "x" + std::to_string(mask.rows));
    }
    valid.setTo(0, mask == 0);
  }
  return FeatureTracker(options, camera.Clone(), std::move(valid));
}

FeatureTracker::FeatureTracker(const FrontendOptions& options, std::unique_ptr<CameraModel> camera, cv::Mat mask)
    : options_(options), camera_(std::move(camera)), mask_(std::move(mask)) {
  focal_px_ = camera_->mean_focal_length_px();
  // Borders are excluded once here so that detection and tracking share one validity test.
  const int border = static_cast<int>(std::ceil(options_.border_px));
  if (border > 0) {
    const int w = mask_.cols;
    const int h = mask_.rows;
    mask_.rowRange(0, std::min(border, h)).setTo(0);
    mask_.rowRange(std::max(h - border, 0), h).setTo(0);
    mask_.colRange(0, std::min(border, w)).setTo(0);
    mask_.colRange(std::max(w - border, 0), w).setTo(0);
  }
  if (options_.clahe_enabled) {
    clahe_ = cv::createCLAHE(options_.clahe_clip_limit, cv::Size(options_.clahe_tiles, options_.clahe_tiles));
  }
  cell_width_ = static_cast<double>(camera_->width()) / options_.grid_cols;
  cell_height_ = static_cast<double>(camera_->height()) / options_.grid_rows;
}

Status FeatureTracker::CheckInput(double t, const cv::Mat& image) const {
  const std::string where = "FeatureTracker::Process(t=" + TimeText(t) + "): ";
  if (!std::isfinite(t)) return Status::Error(where + "time is not finite");
  if (image.empty()) return Status::Error(where + "image is empty");
  if (image.type() != CV_8UC1) {
    return Status::Error(where + "image must be 8-bit single-channel (CV_8UC1), got " + cv::typeToString(image.type()));
  }
  if (image.cols != camera_->width() || image.rows != camera_->height()) {
    return Status::Error(where + "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         ", camera is " + std::to_string(camera_->width()) + "x" + std::to_string(camera_->height()));
  }
  if (last_t_ && t <= *last_t_) {
    return Status::Error(where + "not after the previous frame (t=" + TimeText(*last_t_) + "); frame dropped");
  }
  return Status::Ok();
}

void FeatureTracker::ClearTracks() {
  pts_.clear();
  normalized_.clear();
  ids_.clear();
  lengths_.clear();
  prev_pts_.clear();
  prev_normalized_.clear();
  is_new_.clear();
  references_.clear();
}

void FeatureTracker::Reset() {
  ClearTracks();
  last_t_.reset();
}

StatusOr<TrackedFrame> FeatureTracker::Process(double t, const cv::Mat& image,
                                               const std::optional<Eigen::Quaterniond>& R_prev_curr) {
  if (Status s = CheckInput(t, image); !s.ok()) return s;

  TrackedFrame frame;
  frame.t = t;
  const bool gap = last_t_ && t - *last_t_ > options_.max_frame_gap_s;
  if (!last_t_ || gap) {
    if (gap) {
      LOG(WARNING) << "FeatureTracker: " << t - *last_t_ << " s gap before t=" << TimeText(t)
                   << " exceeds max_frame_gap_s; tracks reset";
    }
    ClearTracks();
    frame.stats.reset = true;
  }
  const double dt = last_t_ ? t - *last_t_ : 0.0;

  const cv::Mat* input = &image;
  if (clahe_) {
    clahe_->apply(image, work_image_);
    input = &work_image_;
  }
  const cv::Size window(options_.window_size_px, options_.window_size_px);
  // No reuse of the caller's buffer: the pyramid outlives this call.
  cv::buildOpticalFlowPyramid(*input, pyramid_curr_, window, options_.pyramid_levels, /*withDerivatives=*/true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, /*tryReuseInputImage=*/false);

  if (!pts_.empty()) {
    TrackPrevious(R_prev_curr, &frame.stats);
    if (options_.affine_refinement) RefineWithReferences(*input);
    RejectWithRansac(&frame.stats);
    RemoveCrowded(&frame.stats);
  }
  frame.stats.tracked = static_cast<int>(pts_.size());
  frame.stats.detected = DetectNew(*input, DetectionImage());
  FillOutput(dt, &frame);

  std::swap(pyramid_prev_, pyramid_curr_);
  last_t_ = t;
  return frame;
}

bool FeatureTracker::Trackable(const cv::Point2f& p) const {
  if (!camera_->InImage(ToEigen(p), options_.border_px)) return false;
  return mask_.at<unsigned char>(cvRound(p.y), cvRound(p.x)) != 0;
}

void FeatureTracker::PredictWithRotation(const Eigen::Quaterniond& R_prev_curr) {
  const Eigen::Matrix3d R_curr_prev = R_prev_curr.conjugate().toRotationMatrix();
  for (size_t i = 0; i < pts_.size(); ++i) {
    const Eigen::Vector3d bearing_curr = R_curr_prev * normalized_[i].homogeneous();
    Eigen::Vector2d uv;
    if (bearing_curr.z() > 0.0 && camera_->Project(bearing_curr, &uv)) tracked_pts_[i] = ToCv(uv);
  }
}

void FeatureTracker::TrackPrevious(const std::optional<Eigen::Quaterniond>& R_prev_curr, FrameStats* stats) {
  const size_t n = pts_.size();
  tracked_pts_.assign(pts_.begin(), pts_.end());
  if (R_prev_curr && options_.use_rotation_prediction) PredictWithRotation(*R_prev_curr);

  const cv::Size window(options_.window_size_px, options_.window_size_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options_.max_iterations,
                                  options_.convergence_eps_px);
  back_pts_.assign(tracked_pts_.begin(), tracked_pts_.end());  // the prediction, for now
  cv::calcOpticalFlowPyrLK(pyramid_prev_, pyramid_curr_, pts_, tracked_pts_, status_, cv::noArray(), window,
                           options_.pyramid_levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  // The backward search starts from the new position moved by the inverse of the predicted
  // motion, not at the old position: starting there would bias the check towards passing.
  for (size_t i = 0; i < n; ++i) back_pts_[i] = tracked_pts_[i] - (back_pts_[i] - pts_[i]);
  // Over the whole pyramid: giving each point only the levels its distance to undo needs rejected
  // as many tracks but made the estimator's trajectory worse (rendered MH_01 ATE 0.018 -> 0.026 m).
  cv::calcOpticalFlowPyrLK(pyramid_curr_, pyramid_prev_, tracked_pts_, back_pts_, back_status_, cv::noArray(), window,
                           options_.pyramid_levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);

  const double fb_sq = options_.fb_threshold_px * options_.fb_threshold_px;
  keep_.assign(n, 0);
  tracked_normalized_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    if (!status_[i] || !Trackable(tracked_pts_[i]) ||
        !camera_->PixelToNormalized(ToEigen(tracked_pts_[i]), &tracked_normalized_[i])) {
      ++stats->lost_klt;
      continue;
    }
    const cv::Point2f d = back_pts_[i] - pts_[i];
    if (!back_status_[i] || d.dot(d) > fb_sq) {
      ++stats->rejected_fb;
      continue;
    }
    keep_[i] = 1;
  }
  prev_pts_.swap(pts_);
  pts_.swap(tracked_pts_);
  prev_normalized_.swap(normalized_);
  normalized_.swap(tracked_normalized_);
  for (int& length : lengths_) ++length;
  std::fill(is_new_.begin(), is_new_.end(), 0);
  Compact();
}

void FeatureTracker::Reanchor(const cv::Mat& image, size_t i) {
  Reference& r = references_[i];
  r.warp.A.setIdentity();
  r.warp.centre = ToEigen(pts_[i]);
  r.patch.Build(image, r.warp.centre, options_.affine_half_window_px, options_.affine_patch_stride_px);
}

void FeatureTracker::RefineWithReferences(const cv::Mat& image) {
  const AffineAlignmentOptions align{kAffineMaxIterations, kAffineConvergenceEpsPx};
  for (size_t i = 0; i < pts_.size(); ++i) {
    Reference& r = references_[i];
    if (!r.patch.valid()) {
      Reanchor(image, i);
      continue;
    }
    // KLT gives the translation; the shape carries over from the previous frame.
    AffineWarp warp{r.warp.A, ToEigen(pts_[i])};
    const AffineAlignmentResult result = AlignAffine(r.patch, image, align, &warp);
    Eigen::Vector2d refined_normalized;
    const bool accepted = result.converged && result.residual_ratio <= options_.affine_max_residual &&
                          (warp.centre - ToEigen(pts_[i])).norm() <= kMaxAffineCorrectionPx &&
                          Trackable(ToCv(warp.centre)) && camera_->PixelToNormalized(warp.centre, &refined_normalized);
    if (!accepted) {
      Reanchor(image, i);
      continue;
    }
    pts_[i] = ToCv(warp.centre);
    normalized_[i] = refined_normalized;
    r.warp = warp;
    if (AffineDistortion(warp) > options_.affine_max_distortion) Reanchor(image, i);
  }
}

void FeatureTracker::RejectWithRansac(FrameStats* stats) {
  const size_t n = pts_.size();
  if (!options_.ransac_enabled || n < static_cast<size_t>(kMinPointsForFundamental)) return;
  ransac_prev_.resize(n);
  ransac_curr_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    ransac_prev_[i] = ToCv(prev_normalized_[i]);
    ransac_curr_[i] = ToCv(normalized_[i]);
  }
  const double threshold = options_.ransac_threshold_px / focal_px_;
  const cv::Mat F = cv::findFundamentalMat(ransac_prev_, ransac_curr_, cv::FM_RANSAC, threshold,
                                           options_.ransac_confidence, ransac_inliers_);
  // No model (degenerate configuration): nothing can be called an outlier.
  if (F.empty() || ransac_inliers_.size() != n) return;
  keep_.assign(ransac_inliers_.begin(), ransac_inliers_.end());
  stats->rejected_ransac = static_cast<int>(n) - cv::countNonZero(ransac_inliers_);
  Compact();
}

void FeatureTracker::RemoveCrowded(FrameStats* stats) {
  const size_t n = pts_.size();
  order_.resize(n);
  for (size_t i = 0; i < n; ++i) order_[i] = static_cast<int>(i);
  // Longest tracks first; ids break ties so the result does not depend on the sort.
  std::sort(order_.begin(), order_.end(), [this](int a, int b) {
    return lengths_[a] != lengths_[b] ? lengths_[a] > lengths_[b] : ids_[a] < ids_[b];
  });
  mask_.copyTo(occupancy_);
  const int radius = cvRound(options_.min_distance_px);
  keep_.assign(n, 0);
  for (int i : order_) {
    const cv::Point pixel(cvRound(pts_[i].x), cvRound(pts_[i].y));
    if (occupancy_.at<unsigned char>(pixel) == 0) {
      ++stats->removed_crowded;
      continue;
    }
    keep_[i] = 1;
    cv::circle(occupancy_, pixel, radius, cv::Scalar(0), cv::FILLED);
  }
  Compact();
}

int FeatureTracker::CellOf(const cv::Point2f& p) const {
  const int col = std::min(static_cast<int>(p.x / cell_width_), options_.grid_cols - 1);
  const int row = std::min(static_cast<int>(p.y / cell_height_), options_.grid_rows - 1);
  return row * options_.grid_cols + col;
}

const cv::Mat& FeatureTracker::DetectionImage() const {
  // With derivatives, the pyramid holds [image, derivatives] per level.
  return pyramid_curr_[2 * options_.detection_level];
}

void FeatureTracker::CollectCandidates(const cv::Mat& level_image) {
  const int scale = 1 << options_.detection_level;
  corner_response_.Compute(level_image, options_.corner_block_size, &response_);
  double max_response = 0.0;
  cv::minMaxLoc(response_, nullptr, &max_response);
  candidates_.clear();
  if (!(max_response > 0.0)) return;
  const float threshold = static_cast<float>(options_.quality_level * max_response);
  const int cols = response_.cols;
  free_row_.resize(cols);
  peak_row_.resize(cols);
  // Columns whose full-resolution pixel x * scale lies inside the image.
  const int inside_cols = std::min(cols, (occupancy_.cols - 1) / scale + 1);
  for (int y = 1; y + 1 < response_.rows; ++y) {
    // Level pixel (x, y) sits at full-resolution pixel (x, y) * scale.
    const int full_y = std::min(y * scale, occupancy_.rows - 1);
    const unsigned char* __restrict occupied = occupancy_.ptr<unsigned char>(full_y);
    unsigned char* __restrict free = free_row_.data();
    for (int x = 0; x < inside_cols; ++x) free[x] = occupied[x * scale];
    for (int x = inside_cols; x < cols; ++x) free[x] = occupied[occupancy_.cols - 1];
    // Branch-free (vectorizable) flags first: nearly every pixel fails one of the tests, and
    // testing them one by one was most of the detection's scan time.
    const float* __restrict above = response_.ptr<float>(y - 1);
    const float* __restrict row = response_.ptr<float>(y);
    const float* __restrict below = response_.ptr<float>(y + 1);
    unsigned char* __restrict peak = peak_row_.data();
    for (int x = 1; x + 1 < cols; ++x) {
      const float v = row[x];
      peak[x] = static_cast<unsigned char>((v >= threshold) & (free[x] != 0) & (v >= row[x - 1]) & (v >= row[x + 1]) &
                                           (v >= above[x - 1]) & (v >= above[x]) & (v >= above[x + 1]) &
                                           (v >= below[x - 1]) & (v >= below[x]) & (v >= below[x + 1]));
    }
    const unsigned char* end = peak + cols - 1;
    for (const unsigned char* p = peak + 1; p < end; ++p) {
      p = static_cast<const unsigned char*>(std::memchr(p, 1, end - p));
      if (p == nullptr) break;
      const int x = static_cast<int>(p - peak);
      candidates_.push_back({row[x], std::min(x * scale, occupancy_.cols - 1), full_y});
    }
  }
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) {
    if (a.response != b.response) return a.response > b.response;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
}

int FeatureTracker::AcceptCandidates(int needed, int per_cell_quota) {
  const int radius = cvRound(options_.min_distance_px);
  int accepted = 0;
  for (const Candidate& c : candidates_) {
    if (accepted == needed) break;
    if (occupancy_.at<unsigned char>(c.y, c.x) == 0) continue;
    const cv::Point2f p(static_cast<float>(c.x), static_cast<float>(c.y));
    int& count = cell_counts_[CellOf(p)];
    if (count >= per_cell_quota) continue;
    ++count;
    ++accepted;
    new_pts_.push_back(p);
    cv::circle(occupancy_, cv::Point(c.x, c.y), radius, cv::Scalar(0), cv::FILLED);
  }
  return accepted;
}

void FeatureTracker::SnapToCorners(const cv::Mat& image, float max_shift_px, std::vector<cv::Point2f>* pts) {
  if (pts->empty()) return;
  refined_pts_.assign(pts->begin(), pts->end());
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options_.max_iterations,
                                  options_.convergence_eps_px);
  cv::cornerSubPix(image, refined_pts_, cv::Size(kSubpixelHalfWindow, kSubpixelHalfWindow), cv::Size(-1, -1), criteria);
  for (size_t i = 0; i < pts->size(); ++i) {
    const cv::Point2f d = refined_pts_[i] - (*pts)[i];
    if (d.dot(d) <= max_shift_px * max_shift_px) (*pts)[i] = refined_pts_[i];
  }
}

int FeatureTracker::DetectNew(const cv::Mat& image, const cv::Mat& level_image) {
  const int needed = options_.max_features - static_cast<int>(pts_.size());
  if (needed <= 0) return 0;
  if (pts_.empty()) mask_.copyTo(occupancy_);  // else RemoveCrowded left the free area in occupancy_
  CollectCandidates(level_image);

  const int cells = options_.grid_cols * options_.grid_rows;
  cell_counts_.assign(cells, 0);
  for (const cv::Point2f& p : pts_) ++cell_counts_[CellOf(p)];
  const int quota = (options_.max_features + cells - 1) / cells;
  new_pts_.clear();
  const int first = AcceptCandidates(needed, quota);
  // Textured cells take up what textureless ones could not use.
  if (first < needed) AcceptCandidates(needed - first, options_.max_features);
  if (new_pts_.empty()) return 0;

  if (options_.subpixel_refinement) {
    // A move beyond the detection level's pixel means no corner near the response peak (e.g. a
    // blob): keep the peak, which also keeps the min-distance spacing nearly intact.
    SnapToCorners(image, static_cast<float>(1 << options_.detection_level), &new_pts_);
  }
  int added = 0;
  for (const cv::Point2f& p : new_pts_) {
    Eigen::Vector2d xy;
    if (!Trackable(p) || !camera_->PixelToNormalized(ToEigen(p), &xy)) continue;
    pts_.push_back(p);
    normalized_.push_back(xy);
    ids_.push_back(next_id_++);
    lengths_.push_back(1);
    prev_pts_.push_back(p);
    prev_normalized_.push_back(xy);
    is_new_.push_back(1);
    if (options_.affine_refinement) {
      references_.emplace_back();
      Reanchor(image, pts_.size() - 1);
    }
    ++added;
  }
  return added;
}

void FeatureTracker::Compact() {
  size_t j = 0;
  for (size_t i = 0; i < keep_.size(); ++i) {
    if (!keep_[i]) continue;
    pts_[j] = pts_[i];
    normalized_[j] = normalized_[i];
    ids_[j] = ids_[i];
    lengths_[j] = lengths_[i];
    prev_pts_[j] = prev_pts_[i];
    prev_normalized_[j] = prev_normalized_[i];
    is_new_[j] = is_new_[i];
    if (options_.affine_refinement && j != i) std::swap(references_[j], references_[i]);
    ++j;
  }
  pts_.resize(j);
  normalized_.resize(j);
  ids_.resize(j);
  lengths_.resize(j);
  prev_pts_.resize(j);
  prev_normalized_.resize(j);
  is_new_.resize(j);
  if (options_.affine_refinement) references_.resize(j);
}

void FeatureTracker::FillOutput(double dt, TrackedFrame* frame) const {
  frame->features.resize(pts_.size());
  for (size_t i = 0; i < pts_.size(); ++i) {
    FeatureObservation& f = frame->features[i];
    f.id = ids_[i];
    f.pixel = ToEigen(pts_[i]);
    f.normalized = normalized_[i];
    f.track_length = lengths_[i];
    f.velocity = (is_new_[i] || dt <= 0.0) ? Eigen::Vector2d::Zero()
                                           : Eigen::Vector2d((normalized_[i] - prev_normalized_[i]) / dt);
  }
}

}  // namespace vio
