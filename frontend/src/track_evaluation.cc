#include "vio/frontend/track_evaluation.h"

#include <cmath>
#include <numeric>

#include "vio/core/parallax.h"
#include "vio/core/so3.h"
#include "vio/core/stats.h"

namespace vio {
namespace {

/// Distance (pixels) of normalized point x from the line l (l^T [x; 1] = 0, normalized
/// coordinates), measured in the undistorted image with focal lengths fx, fy.
double LineDistancePx(const Eigen::Vector3d& l, const Eigen::Vector2d& x, double fx, double fy) {
  // In pixels u = fx x + cx: the line's normal scales by (1/fx, 1/fy) and the residual is unchanged.
  const double nx = l.x() / fx;
  const double ny = l.y() / fy;
  return std::abs(l.dot(x.homogeneous())) / std::hypot(nx, ny);
}

}  // namespace

std::optional<double> EpipolarDistancePx(const Eigen::Vector2d& x_a, const Eigen::Vector2d& x_b, const Pose& T_a_b,
                                         double fx, double fy) {
  if (T_a_b.p().squaredNorm() == 0.0) return std::nullopt;
  // Only the baseline direction matters: scale does not change the line.
  const Eigen::Matrix3d E = Hat(T_a_b.p().normalized()) * T_a_b.R();
  const Eigen::Vector3d line_a = E * x_b.homogeneous();
  const Eigen::Vector3d line_b = E.transpose() * x_a.homogeneous();
  if (line_a.head<2>().squaredNorm() == 0.0 || line_b.head<2>().squaredNorm() == 0.0) return std::nullopt;
  return 0.5 * (LineDistancePx(line_a, x_a, fx, fy) + LineDistancePx(line_b, x_b, fx, fy));
}

std::optional<double> RotationOnlyErrorPx(const Eigen::Vector2d& x_a, const Eigen::Vector2d& x_b,
                                          const Eigen::Quaterniond& R_a_b, double fx, double fy) {
  const Eigen::Vector3d bearing_b = R_a_b.conjugate() * x_a.homogeneous();
  if (bearing_b.z() <= 0.0) return std::nullopt;
  const Eigen::Vector2d d = bearing_b.hnormalized() - x_b;
  return std::hypot(fx * d.x(), fy * d.y());
}

void AccumulateTrackGeometryErrors(const TrackedFrame& a, const TrackedFrame& b, const Pose& T_a_b,
                                   const CameraModel& camera, TrackGeometryErrors* errors) {
  const double fx = camera.params()[0];
  const double fy = camera.params()[1];
  errors->baseline_m.push_back(T_a_b.p().norm());
  ForEachCommonFeature(a, b, [&](const FeatureObservation& fa, const FeatureObservation& fb) {
    if (auto e = EpipolarDistancePx(fa.normalized, fb.normalized, T_a_b, fx, fy)) {
      errors->epipolar_px.push_back(*e);
    }
    if (auto r = RotationOnlyErrorPx(fa.normalized, fb.normalized, T_a_b.q(), fx, fy)) {
      errors->rotation_only_px.push_back(*r);
    }
  });
}

void TrackSequenceStats::Add(const TrackedFrame& frame, const std::optional<Pose>& T_w_c) {
  ++frames_;
  features_ += static_cast<long long>(frame.features.size());
  for (const FeatureObservation& f : frame.features) track_lengths_[f.id] = f.track_length;
  const FrameStats& s = frame.stats;
  ransac_candidates_ += s.tracked + s.removed_crowded + s.rejected_ransac;
  ransac_rejected_ += s.rejected_ransac;
  fb_candidates_ += s.tracked + s.removed_crowded + s.rejected_ransac + s.rejected_fb;
  fb_rejected_ += s.rejected_fb;
  if (previous_ && previous_T_w_c_ && T_w_c) {
    AccumulateTrackGeometryErrors(*previous_, frame, previous_T_w_c_->Inverse() * *T_w_c, *camera_, &errors_);
  }
  previous_ = frame;
  previous_T_w_c_ = T_w_c;
}

TrackSequenceSummary TrackSequenceStats::Summary() const {
  TrackSequenceSummary out;
  out.frames = frames_;
  if (frames_ > 0) out.features_per_frame_mean = static_cast<double>(features_) / frames_;
  std::vector<double> lengths;
  lengths.reserve(track_lengths_.size());
  for (const auto& entry : track_lengths_) lengths.push_back(entry.second);
  if (!lengths.empty()) {
    out.track_length_mean = std::accumulate(lengths.begin(), lengths.end(), 0.0) / lengths.size();
    out.track_length_median = Median(lengths);
  }
  if (ransac_candidates_ > 0) out.ransac_reject_ratio = static_cast<double>(ransac_rejected_) / ransac_candidates_;
  if (fb_candidates_ > 0) out.fb_reject_ratio = static_cast<double>(fb_rejected_) / fb_candidates_;
  if (!errors_.epipolar_px.empty()) {
    out.epipolar_error_px_median = Median(errors_.epipolar_px);
    out.epipolar_error_px_p95 = Percentile(errors_.epipolar_px, 0.95);
  }
  if (!errors_.rotation_only_px.empty()) out.rotation_only_error_px_median = Median(errors_.rotation_only_px);
  if (!errors_.baseline_m.empty()) out.baseline_m_median = Median(errors_.baseline_m);
  return out;
}

}  // namespace vio
