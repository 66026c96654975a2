// Landmark bookkeeping and the two-way marginalization of the window (Yang & Shen VII).

#include <algorithm>
#include <cmath>

#include "estimator_impl.h"
#include "vio/backend/marginalization.h"

namespace vio {

using estimator_internal::Observation;

void SlidingWindowEstimator::Impl::AddObservations(const TrackedFrame& frame, FrameState* state) {
  for (const FeatureObservation& f : frame.features) {
    Landmark& landmark = landmarks[f.id];
    const bool has_velocity = f.track_length > 1;
    // The feature velocity model shifts every observation, the host included: a new feature's
    // first observation borrows the velocity measured at its second.
    if (has_velocity && landmark.observations.size() == 1 && !landmark.observations.front().has_velocity) {
      landmark.observations.front().velocity = f.velocity;
      landmark.observations.front().has_velocity = true;
    }
    landmark.observations.push_back(Observation{state, f.normalized, f.velocity, has_velocity});
  }
}

void SlidingWindowEstimator::Impl::TriangulateNew() {
  const Pose T_b_c = FromPoseBlock(extrinsic.data());
  estimator_internal::TriangulationLimits limits;
  limits.min_angle_rad = opts().min_triangulation_angle_deg * M_PI / 180.0;
  limits.min_depth_m = opts().min_depth_m;
  limits.max_depth_m = opts().max_depth_m;
  for (auto& [id, landmark] : landmarks) {
    if (landmark.triangulated || landmark.observations.size() < 2) continue;
    const std::optional<double> depth =
        estimator_internal::TriangulateHostDepth(landmark, T_b_c, td, opts().reprojection_model, limits);
    if (!depth) continue;
    landmark.inverse_depth = 1.0 / *depth;
    landmark.triangulated = true;
  }
}

void SlidingWindowEstimator::Impl::Reanchor(Landmark* landmark) {
  if (landmark->triangulated && landmark->observations.size() >= 2) {
    const Pose T_b_c = FromPoseBlock(extrinsic.data());
    const Eigen::Vector3d p_w = estimator_internal::LandmarkPointW(*landmark, T_b_c, td, opts().reprojection_model);
    const estimator_internal::Ray new_host =
        estimator_internal::ObservationRay(landmark->observations[1], T_b_c, td, opts().reprojection_model);
    const double depth = (new_host.T_w_c.Inverse() * p_w).z();
    // Keeping the depth along the new host's measured ray (as VINS-Mono does); a point that is not
    // in front of the new host is triangulated again later.
    if (depth >= opts().min_depth_m && depth <= opts().max_depth_m) {
      landmark->inverse_depth = 1.0 / depth;
    } else {
      landmark->triangulated = false;
    }
  }
  landmark->observations.erase(landmark->observations.begin());
}

void SlidingWindowEstimator::Impl::DropObservationsOf(const FrameState* frame) {
  for (auto it = landmarks.begin(); it != landmarks.end();) {
    Landmark& l = it->second;
    if (l.host() == frame) {
      Reanchor(&l);
    } else {
      l.Erase(frame);
    }
    it = l.observations.empty() ? landmarks.erase(it) : std::next(it);
  }
}

bool SlidingWindowEstimator::Impl::SecondNewestIsKeyframe() const {
  const size_t n = frames.size();
  const FrameState* second = frames[n - 2].get();
  // A frame without features carries only IMU: merging it loses nothing.
  if (second->num_features == 0) return false;
  // While the frames before have been weak (too few tracked landmarks, e.g. after the frontend
  // restarted its tracks), every frame with features is kept: merging them would drop the new
  // tracks' observations before they reach min_observations and a baseline to triangulate.
  if (weak_frames > 0) return true;
  const estimator_internal::Parallax parallax =
      estimator_internal::FrameParallax(landmarks, second, frames[n - 3].get());
  return parallax.common < opts().keyframe_min_common_features ||
         parallax.mean * sensors.focal_length_px >= opts().keyframe_parallax_px;
}

Status SlidingWindowEstimator::Impl::MarginalizeOldest() {
  FrameState* oldest = frames.front().get();
  const FrameState* newest = frames.back().get();
  // Landmarks hosted in the oldest state: those no longer tracked are marginalized with it (their
  // observations become prior information); those still tracked continue from their next
  // observation and give up only the host observation. VINS-Mono marginalizes the tracked ones too
  // and keeps them, which counts their remaining observations twice; on the simulated circle the
  // consistent variant is also the more accurate (ATE 0.03-0.04 m against 0.06-0.13 m, 3 seeds).
  std::vector<Landmark*> marginalized;
  std::vector<FeatureId> marginalized_ids;
  std::vector<Landmark*> reanchored;
  const std::vector<Landmark*> selected = SelectLandmarks();
  for (auto& [id, landmark] : landmarks) {
    if (landmark.host() != oldest) continue;
    const bool in_problem = std::find(selected.begin(), selected.end(), &landmark) != selected.end();
    if (in_problem && landmark.observations.back().frame != newest) {
      marginalized.push_back(&landmark);
      marginalized_ids.push_back(id);
    } else {
      reanchored.push_back(&landmark);
    }
  }

  ceres::Problem problem(ProblemOptions());
  AddStateBlocks(&problem);
  AddPriors(&problem);
  AddImuFactor(&problem, 1);
  std::vector<double*> dropped = {oldest->pose.data(), oldest->speed_bias.data()};
  for (Landmark* l : marginalized) {
    AddLandmarkFactors(&problem, *l, &l->inverse_depth);
    dropped.push_back(&l->inverse_depth);
  }
  if (Status s = ReplacePriors(problem, dropped); !s.ok()) return s;

  for (Landmark* l : reanchored) Reanchor(l);
  for (FeatureId id : marginalized_ids) landmarks.erase(id);
  for (auto it = landmarks.begin(); it != landmarks.end();) {
    it = it->second.observations.empty() ? landmarks.erase(it) : std::next(it);
  }
  frames.pop_front();
  frames.front()->preintegration.reset();
  return Status::Ok();
}

namespace {

bool Touches(const LinearPrior& prior, const std::vector<double*>& blocks) {
  return std::any_of(prior.blocks().begin(), prior.blocks().end(), [&](const PriorBlock& b) {
    return std::find(blocks.begin(), blocks.end(), b.values) != blocks.end();
  });
}

}  // namespace

Status SlidingWindowEstimator::Impl::ReplacePriors(const ceres::Problem& problem, const std::vector<double*>& dropped) {
  StatusOr<LinearPrior> result = Marginalize(problem, dropped, options.marginalization);
  if (!result.ok()) return result.status();
  priors.erase(std::remove_if(priors.begin(), priors.end(),
                              [&](const std::shared_ptr<const LinearPrior>& p) { return Touches(*p, dropped); }),
               priors.end());
  if (!result->empty()) priors.push_back(std::make_shared<const LinearPrior>(std::move(result).value()));
  return Status::Ok();
}

Status SlidingWindowEstimator::Impl::MarginalizeOutOfPriors(const std::vector<double*>& blocks) {
  if (std::none_of(priors.begin(), priors.end(),
                   [&](const std::shared_ptr<const LinearPrior>& p) { return Touches(*p, blocks); })) {
    return Status::Ok();
  }
  ceres::Problem problem(ProblemOptions());
  AddStateBlocks(&problem);
  AddPriors(&problem);
  return ReplacePriors(problem, blocks);
}

Status SlidingWindowEstimator::Impl::MarginalizeSecondNewest() {
  const size_t n = frames.size();
  FrameState* second = frames[n - 2].get();
  FrameState* newest = frames[n - 1].get();
  if (Status s = MarginalizeOutOfPriors({second->pose.data(), second->speed_bias.data()}); !s.ok()) return s;
  auto merged = std::make_shared<ImuPreintegration>(*second->preintegration);
  if (Status s = merged->Append(*newest->preintegration); !s.ok()) return s;
  newest->preintegration = std::move(merged);
  DropObservationsOf(second);
  frames.erase(frames.end() - 2);
  return Status::Ok();
}

}  // namespace vio
