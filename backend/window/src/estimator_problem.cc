// The Ceres problem of one window: built afresh for every solve (the factors' constant rates and
// information follow the current estimate), solved with landmarks eliminated first. The states'
// capture poses (an Exp and a rotation matrix each) are computed once per evaluation point by an
// evaluation callback and shared by all the reprojection factors of a state.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include <ceres/evaluation_callback.h>
#include <ceres/ordered_groups.h>
#include <ceres/solver.h>

#include "estimator_impl.h"
#include "vio/backend/imu_factor.h"
#include "vio/backend/marginal_covariance.h"
#include "vio/backend/marginalization_factor.h"
#include "vio/backend/reprojection_factor_feature_velocity.h"
#include "vio/backend/reprojection_factor_imu_interp.h"

namespace vio {

using estimator_internal::Landmark;
using estimator_internal::Observation;
using estimator_internal::StateCapture;

ceres::Problem::Options SlidingWindowEstimator::Impl::ProblemOptions() const {
  ceres::Problem::Options o;
  // The manifold and the loss are members shared by every problem; factors are owned by the problem.
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

std::vector<Landmark*> SlidingWindowEstimator::Impl::SelectLandmarks() {
  std::vector<Landmark*> selected;
  for (auto& [id, landmark] : landmarks) {
    if (landmark.triangulated && static_cast<int>(landmark.observations.size()) >= opts().min_observations) {
      selected.push_back(&landmark);
    }
  }
  const int cap = opts().max_landmarks;
  if (cap > 0 && static_cast<int>(selected.size()) > cap) {
    std::stable_sort(selected.begin(), selected.end(), [](const Landmark* a, const Landmark* b) {
      return a->observations.size() > b->observations.size();
    });
    selected.resize(cap);
  }
  return selected;
}

void SlidingWindowEstimator::Impl::AddStateBlocks(ceres::Problem* problem) {
  for (const auto& f : frames) {
    problem->AddParameterBlock(f->pose.data(), kPoseBlockSize, &pose_manifold);
    problem->AddParameterBlock(f->speed_bias.data(), kSpeedBiasBlockSize);
  }
  problem->AddParameterBlock(extrinsic.data(), kPoseBlockSize, &pose_manifold);
  problem->AddParameterBlock(&td, 1);
  if (!opts().estimate_extrinsic) problem->SetParameterBlockConstant(extrinsic.data());
  if (!opts().estimate_td) problem->SetParameterBlockConstant(&td);
}

void SlidingWindowEstimator::Impl::AddPriors(ceres::Problem* problem) const {
  for (const auto& prior : priors) {
    auto* factor = new MarginalizationFactor(prior);
    problem->AddResidualBlock(factor, nullptr, factor->ParameterBlocks());
  }
}

void SlidingWindowEstimator::Impl::AddImuFactor(ceres::Problem* problem, size_t k) const {
  FrameState& i = *frames[k - 1];
  FrameState& j = *frames[k];
  problem->AddResidualBlock(new ImuFactor(j.preintegration), nullptr, i.pose.data(), i.speed_bias.data(), j.pose.data(),
                            j.speed_bias.data());
}

namespace {

// The imu-interpolation factor's constants of a state, taken from its current estimate.
InterpolatedObservation StateRates(const estimator_internal::FrameState& f) {
  InterpolatedObservation rates;
  rates.angular_rate_b = f.gyro - f.bg();
  rates.velocity_b = f.T_w_b().q().conjugate() * f.v_w_b();
  rates.td_ref = f.td_ref;
  return rates;
}

// Every state's rates, with its capture pose at the current estimate.
std::vector<StateCapture> CapturesAt(const std::deque<std::unique_ptr<estimator_internal::FrameState>>& frames,
                                     double td) {
  std::vector<StateCapture> captures(frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    captures[k].frame = frames[k].get();
    captures[k].rates = StateRates(*frames[k]);
    captures[k].cache.Update(frames[k]->pose.data(), backend_internal::MotionOf(captures[k].rates, td));
  }
  return captures;
}

// Refreshes the states' capture poses at every evaluation point of a solve: Ceres has written the
// point into the parameter blocks (the frames' poses and td) before calling it.
class StateCaptureUpdate final : public ceres::EvaluationCallback {
 public:
  StateCaptureUpdate(std::vector<estimator_internal::StateCapture>* captures, const double* td)
      : captures_(captures), td_(td) {}
  void PrepareForEvaluation(bool /*evaluate_jacobians*/, bool /*new_evaluation_point*/) override {
    for (auto& c : *captures_) {
      c.cache.Update(c.frame->pose.data(), backend_internal::MotionOf(c.rates, *td_));
    }
  }

 private:
  std::vector<estimator_internal::StateCapture>* captures_;
  const double* td_;
};

}  // namespace

ceres::CostFunction* SlidingWindowEstimator::Impl::MakeReprojectionFactor(
    const Observation& host, const Observation& target, double sqrt_information,
    const std::vector<StateCapture>* captures) const {
  if (opts().reprojection_model == ReprojectionModel::kFeatureVelocity) {
    return new ReprojectionFactorFeatureVelocity(VelocityObservation{host.uv, host.velocity, host.frame->td_ref},
                                                 VelocityObservation{target.uv, target.velocity, target.frame->td_ref},
                                                 sqrt_information);
  }
  auto capture_of = [captures](const Observation& o) -> const StateCapture* {
    if (captures == nullptr) return nullptr;
    for (const StateCapture& c : *captures) {
      if (c.frame == o.frame) return &c;
    }
    return nullptr;
  };
  const StateCapture* host_capture = capture_of(host);
  const StateCapture* target_capture = capture_of(target);
  auto interpolated = [](const Observation& o, const StateCapture* capture) {
    InterpolatedObservation io = capture != nullptr ? capture->rates : StateRates(*o.frame);
    io.uv = o.uv;
    return io;
  };
  return new ReprojectionFactorImuInterp(interpolated(host, host_capture), interpolated(target, target_capture),
                                         sqrt_information, host_capture ? &host_capture->cache : nullptr,
                                         target_capture ? &target_capture->cache : nullptr);
}

void SlidingWindowEstimator::Impl::AddLandmarkFactors(ceres::Problem* problem, const Landmark& landmark,
                                                      double* inverse_depth,
                                                      const std::vector<StateCapture>* captures) {
  const double sqrt_information = sensors.focal_length_px / opts().pixel_sigma;
  const Observation& host = landmark.observations.front();
  for (size_t i = 1; i < landmark.observations.size(); ++i) {
    const Observation& target = landmark.observations[i];
    problem->AddResidualBlock(MakeReprojectionFactor(host, target, sqrt_information, captures), loss.get(),
                              host.frame->pose.data(), target.frame->pose.data(), extrinsic.data(), inverse_depth, &td);
  }
}

// The elimination order of a solve, independent of where the blocks live. Ceres keeps the blocks
// of one group in a std::set<double*>, i.e. by address, and takes that order for the elimination
// and for the columns of the reduced system, so the rounding (and after many frames the
// trajectory, through the discrete decisions) would follow the heap layout. The landmarks must
// share group 0 to be eliminated: their blocks are `inverse_depths`, one array in selection order,
// whose addresses increase with the index. Every other block has a group of its own, in window
// order.
std::shared_ptr<ceres::ParameterBlockOrdering> SlidingWindowEstimator::Impl::EliminationOrdering(
    std::vector<double>* inverse_depths) {
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (double& inverse_depth : *inverse_depths) ordering->AddElementToGroup(&inverse_depth, 0);
  int group = 1;
  for (const auto& f : frames) {
    ordering->AddElementToGroup(f->pose.data(), group++);
    ordering->AddElementToGroup(f->speed_bias.data(), group++);
  }
  ordering->AddElementToGroup(extrinsic.data(), group++);
  ordering->AddElementToGroup(&td, group++);
  return ordering;
}

void SlidingWindowEstimator::Impl::ReintegrateIfNeeded() {
  for (size_t k = 1; k < frames.size(); ++k) {
    const FrameState& i = *frames[k - 1];
    frames[k]->preintegration->ReintegrateIfNeeded(i.bg(), i.ba(), opts().reintegrate_gyro_bias_change,
                                                   opts().reintegrate_accel_bias_change);
  }
}

ceres::Problem::Options SlidingWindowEstimator::Impl::CaptureProblemOptions(ceres::EvaluationCallback* update) const {
  ceres::Problem::Options o = ProblemOptions();
  if (opts().reprojection_model == ReprojectionModel::kImuInterpolation) o.evaluation_callback = update;
  return o;
}

std::vector<double> SlidingWindowEstimator::Impl::AddWindow(ceres::Problem* problem,
                                                            const std::vector<Landmark*>& selected,
                                                            const std::vector<StateCapture>* captures) {
  AddStateBlocks(problem);
  problem->SetManifold(frames.front()->pose.data(), &gauge_manifold);
  AddPriors(problem);
  for (size_t k = 1; k < frames.size(); ++k) AddImuFactor(problem, k);
  std::vector<double> inverse_depths(selected.size());
  for (size_t i = 0; i < selected.size(); ++i) {
    inverse_depths[i] = selected[i]->inverse_depth;
    AddLandmarkFactors(problem, *selected[i], &inverse_depths[i], captures);
  }
  return inverse_depths;
}

SlidingWindowEstimator::Impl::SolveReport SlidingWindowEstimator::Impl::Solve(const std::vector<Landmark*>& selected) {
  std::vector<StateCapture> captures = CapturesAt(frames, td);
  StateCaptureUpdate capture_update(&captures, &td);
  ceres::Problem problem(CaptureProblemOptions(&capture_update));
  std::vector<double> inverse_depths = AddWindow(&problem, selected, &captures);

  ceres::Solver::Options o = SolverOptions();
  o.linear_solver_type = selected.empty() ? ceres::DENSE_QR : ceres::DENSE_SCHUR;
  if (!selected.empty()) o.linear_solver_ordering = EliminationOrdering(&inverse_depths);
  SolveReport report = RunSolver(o, &problem, "ceres");
  for (size_t i = 0; i < selected.size(); ++i) selected[i]->inverse_depth = inverse_depths[i];
  if (report.usable && opts().pose_covariance) {
    report.newest_pose_covariance = NewestPoseCovariance(problem, &inverse_depths);
  }
  return report;
}

ceres::Solver::Options SlidingWindowEstimator::Impl::SolverOptions() const {
  ceres::Solver::Options o;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.max_num_iterations = opts().max_num_iterations;
  // 0: no cap, Ceres' default (1e9 s) stays.
  if (opts().max_solver_time_s > 0.0) o.max_solver_time_in_seconds = opts().max_solver_time_s;
  o.function_tolerance = opts().function_tolerance;
  o.num_threads = opts().num_threads;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

SlidingWindowEstimator::Impl::SolveReport SlidingWindowEstimator::Impl::RunSolver(const ceres::Solver::Options& options,
                                                                                  ceres::Problem* problem,
                                                                                  const char* label) {
  ceres::Solver::Summary summary;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  ceres::Solve(options, problem, &summary);
  SolveReport report;
  report.solve_cpu_ms = 1e3 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  report.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  report.iterations = static_cast<int>(summary.iterations.size());
  VLOG(2) << "estimator " << label << ": " << summary.BriefReport() << ", " << summary.num_unsuccessful_steps
          << " unsuccessful steps, linear solver " << summary.linear_solver_time_in_seconds * 1e3 << " ms, residuals "
          << summary.residual_evaluation_time_in_seconds * 1e3 << " ms, jacobians "
          << summary.jacobian_evaluation_time_in_seconds * 1e3 << " ms, preprocessor "
          << summary.preprocessor_time_in_seconds * 1e3 << " ms";
  report.usable = summary.termination_type != ceres::FAILURE && std::isfinite(summary.final_cost);
  if (!report.usable) report.message = std::string(label) + ": " + summary.message;
  return report;
}

SlidingWindowEstimator::Impl::SolveReport SlidingWindowEstimator::Impl::RefineNewest(
    const std::vector<Landmark*>& selected) {
  std::vector<StateCapture> captures = CapturesAt(frames, td);
  StateCaptureUpdate capture_update(&captures, &td);
  ceres::Problem problem(CaptureProblemOptions(&capture_update));
  FrameState& previous = *frames[frames.size() - 2];
  FrameState& newest = *frames.back();
  problem.AddParameterBlock(previous.pose.data(), kPoseBlockSize, &pose_manifold);
  problem.AddParameterBlock(newest.pose.data(), kPoseBlockSize, &pose_manifold);
  AddImuFactor(&problem, frames.size() - 1);
  problem.SetParameterBlockConstant(previous.pose.data());
  problem.SetParameterBlockConstant(previous.speed_bias.data());
  const double sqrt_information = sensors.focal_length_px / opts().pixel_sigma;
  std::vector<double> inverse_depths;
  inverse_depths.reserve(selected.size());
  for (Landmark* l : selected) {
    const Observation& target = l->observations.back();
    if (target.frame != &newest || l->host() == &newest) continue;
    inverse_depths.push_back(l->inverse_depth);
    const Observation& host = l->observations.front();
    problem.AddResidualBlock(MakeReprojectionFactor(host, target, sqrt_information, &captures), loss.get(),
                             host.frame->pose.data(), newest.pose.data(), extrinsic.data(), &inverse_depths.back(),
                             &td);
    problem.SetParameterBlockConstant(host.frame->pose.data());
    problem.SetParameterBlockConstant(&inverse_depths.back());
  }
  if (problem.HasParameterBlock(extrinsic.data())) problem.SetParameterBlockConstant(extrinsic.data());
  if (problem.HasParameterBlock(&td)) problem.SetParameterBlockConstant(&td);

  ceres::Solver::Options o = SolverOptions();
  o.linear_solver_type = ceres::DENSE_QR;
  o.num_threads = 1;  // 15 parameters: nothing to share out
  SolveReport report = RunSolver(o, &problem, "ceres (motion-only)");
  if (report.usable && opts().pose_covariance) report.newest_pose_covariance = WindowPoseCovariance(selected);
  return report;
}

std::optional<PoseCovariance> SlidingWindowEstimator::Impl::WindowPoseCovariance(
    const std::vector<Landmark*>& selected) {
  std::vector<StateCapture> captures = CapturesAt(frames, td);
  StateCaptureUpdate capture_update(&captures, &td);
  ceres::Problem problem(CaptureProblemOptions(&capture_update));
  std::vector<double> inverse_depths = AddWindow(&problem, selected, &captures);
  return NewestPoseCovariance(problem, &inverse_depths);
}

std::optional<PoseCovariance> SlidingWindowEstimator::Impl::NewestPoseCovariance(
    const ceres::Problem& problem, std::vector<double>* inverse_depths) const {
  std::vector<double*> landmarks;
  landmarks.reserve(inverse_depths->size());
  for (double& rho : *inverse_depths) landmarks.push_back(&rho);
  const std::optional<Eigen::MatrixXd> tangent = MarginalCovariance(problem, frames.back()->pose.data(), landmarks);
  if (!tangent || tangent->rows() != kPoseTangentSize) return std::nullopt;
  // The pose block's tangent is [dp, dtheta] (PoseManifold); PoseCovariance orders [dtheta, dp].
  Eigen::PermutationMatrix<kPoseTangentSize> to_rotation_first;
  to_rotation_first.indices() << 3, 4, 5, 0, 1, 2;
  const PoseCovariance c = to_rotation_first * (*tangent) * to_rotation_first.transpose();
  if (!c.allFinite()) return std::nullopt;
  return c;
}

int SlidingWindowEstimator::Impl::RemoveOutliers(const std::vector<Landmark*>& selected) {
  // Unit information: the residual reads in pixels.
  const double sqrt_information = sensors.focal_length_px;
  const double threshold = opts().outlier_threshold_px;
  int removed = 0;
  std::vector<const FrameState*> bad_frames;
  const std::vector<StateCapture> captures = CapturesAt(frames, td);
  for (Landmark* l : selected) {
    const double depth = 1.0 / l->inverse_depth;
    if (!(l->inverse_depth > 0.0) || depth < opts().min_depth_m || depth > opts().max_depth_m) {
      removed += static_cast<int>(l->observations.size());
      l->observations.clear();
      continue;
    }
    bad_frames.clear();
    const Observation& host = l->observations.front();
    for (size_t i = 1; i < l->observations.size(); ++i) {
      const Observation& target = l->observations[i];
      std::unique_ptr<ceres::CostFunction> factor(MakeReprojectionFactor(host, target, sqrt_information, &captures));
      const double* parameters[] = {host.frame->pose.data(), target.frame->pose.data(), extrinsic.data(),
                                    &l->inverse_depth, &td};
      Eigen::Vector2d r;
      if (!factor->Evaluate(parameters, r.data(), nullptr) || !(r.norm() <= threshold))
        bad_frames.push_back(target.frame);
    }
    // A wrong host observation spoils most of the others: then the whole landmark goes.
    if (2 * bad_frames.size() >= l->observations.size() - 1 && !bad_frames.empty()) {
      removed += static_cast<int>(l->observations.size());
      l->observations.clear();
      continue;
    }
    for (const FrameState* f : bad_frames) removed += l->Erase(f) ? 1 : 0;
  }
  for (auto it = landmarks.begin(); it != landmarks.end();) {
    it = it->second.observations.empty() ? landmarks.erase(it) : std::next(it);
  }
  return removed;
}

}  // namespace vio
