#include "vio/initializer/gyro_alignment.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include <ceres/ceres.h>
#include <Eigen/SVD>

#include "vio/core/so3.h"
#include "vio/core/time.h"
#include "vio/initializer/gyro_rotation_factor.h"
#include "vio/initializer/sfm_reprojection_factor.h"

namespace vio {
namespace {

// Bias changes below this keep the first-order correction of the preintegration (rad/s).
constexpr double kBiasReintegrationThreshold = 1e-4;
constexpr int kMaxBiasReintegrations = 3;

Eigen::Quaterniond PositiveW(const Eigen::Quaterniond& q) {
  return q.w() < 0.0 ? Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

// Left (Yang & Shen's Q1) and right (Q2) multiplication matrices in Eigen storage order x, y, z, w.
Eigen::Matrix4d LeftMultiplication(const Eigen::Quaterniond& q) {
  Eigen::Matrix4d m;
  m.topLeftCorner<3, 3>() = q.w() * Eigen::Matrix3d::Identity() + Hat(q.vec());
  m.topRightCorner<3, 1>() = q.vec();
  m.bottomLeftCorner<1, 3>() = -q.vec().transpose();
  m(3, 3) = q.w();
  return m;
}

Eigen::Matrix4d RightMultiplication(const Eigen::Quaterniond& q) {
  Eigen::Matrix4d m;
  m.topLeftCorner<3, 3>() = q.w() * Eigen::Matrix3d::Identity() - Hat(q.vec());
  m.topRightCorner<3, 1>() = q.vec();
  m.bottomLeftCorner<1, 3>() = -q.vec().transpose();
  m(3, 3) = q.w();
  return m;
}

class GyroBiasPrior : public ceres::SizedCostFunction<3, 3> {
 public:
  GyroBiasPrior(const Eigen::Vector3d& bg, double sigma) : bg_(bg), inv_sigma_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    for (int i = 0; i < 3; ++i) residuals[i] = (parameters[0][i] - bg_[i]) * inv_sigma_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> d_r_d_bg(jacobians[0]);
      d_r_d_bg = inv_sigma_ * Eigen::Matrix3d::Identity();
    }
    return true;
  }

 private:
  Eigen::Vector3d bg_;
  double inv_sigma_;
};

struct PairData {
  GyroRotationMeasurement measurement;
  Eigen::Matrix3d sqrt_information;
};

std::vector<PairData> MakePairs(const std::vector<CameraKeyframe>& keyframes, const std::vector<Eigen::Vector3d>& rates,
                                const std::vector<ImuPreintegration>& pims, double camera_sigma) {
  std::vector<PairData> pairs;
  pairs.reserve(pims.size());
  for (size_t k = 0; k < pims.size(); ++k) {
    const Eigen::Quaterniond q_ci_cj = keyframes[k].T_c0_c.q().conjugate() * keyframes[k + 1].T_c0_c.q();
    PairData pair;
    pair.measurement = GyroRotationMeasurement::FromPreintegration(pims[k], q_ci_cj, rates[k], rates[k + 1]);
    const Eigen::Matrix3d cov =
        pims[k].covariance().topLeftCorner<3, 3>() + camera_sigma * camera_sigma * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d information = cov.inverse();
    pair.sqrt_information = Eigen::LLT<Eigen::Matrix3d>(information).matrixU();
    pairs.push_back(pair);
  }
  return pairs;
}

struct SolveState {
  Eigen::Quaterniond q_b_c;
  double dtd = 0.0;
  Eigen::Vector3d bg;
};

bool SolveRotationProblem(const std::vector<PairData>& pairs, const GyroAlignmentOptions& options,
                          const GyroAlignmentGuess& guess, SolveState* state) {
  ceres::Problem problem;
  double q[4] = {state->q_b_c.x(), state->q_b_c.y(), state->q_b_c.z(), state->q_b_c.w()};
  double dtd = state->dtd;
  double bg[3] = {state->bg.x(), state->bg.y(), state->bg.z()};
  for (const PairData& pair : pairs) {
    problem.AddResidualBlock(new GyroRotationFactor(pair.measurement, pair.sqrt_information),
                             new ceres::HuberLoss(options.huber_threshold), q, &dtd, bg);
  }
  problem.SetManifold(q, new RightQuaternionManifold());
  if (!guess.estimate_rotation) problem.SetParameterBlockConstant(q);
  if (!guess.estimate_td) problem.SetParameterBlockConstant(&dtd);
  if (guess.bg_prior_sigma > 0.0) {
    problem.AddResidualBlock(new GyroBiasPrior(guess.bg, guess.bg_prior_sigma), nullptr, bg);
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  state->q_b_c = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
  state->dtd = dtd;
  state->bg = Eigen::Vector3d(bg[0], bg[1], bg[2]);
  return true;
}

// Gauss-Newton covariance of the free parameters, scaled by the variance factor when it exceeds 1.
Eigen::Matrix<double, 7, 7> Covariance(const std::vector<PairData>& pairs, const GyroAlignmentGuess& guess,
                                       const SolveState& state, double* rms_residual) {
  Eigen::Matrix<double, 7, 7> H = Eigen::Matrix<double, 7, 7>::Zero();
  double chi2 = 0.0;
  double sum_sq_angle = 0.0;
  for (const PairData& pair : pairs) {
    GyroRotationJacobians J;
    const Eigen::Vector3d r = EvaluateGyroRotationResidual(pair.measurement, state.q_b_c, state.dtd, state.bg, &J);
    Eigen::Matrix<double, 3, 7> A;
    A << J.d_rotation, J.d_td, J.d_bg;
    A = pair.sqrt_information * A;
    H += A.transpose() * A;
    chi2 += (pair.sqrt_information * r).squaredNorm();
    sum_sq_angle += r.squaredNorm();
  }
  *rms_residual = pairs.empty() ? 0.0 : std::sqrt(sum_sq_angle / static_cast<double>(pairs.size()));
  std::vector<int> free;
  if (guess.estimate_rotation) free.insert(free.end(), {0, 1, 2});
  if (guess.estimate_td) free.push_back(3);
  free.insert(free.end(), {4, 5, 6});
  if (guess.bg_prior_sigma > 0.0) {
    H.bottomRightCorner<3, 3>() += Eigen::Matrix3d::Identity() / (guess.bg_prior_sigma * guess.bg_prior_sigma);
  }
  const int n = static_cast<int>(free.size());
  Eigen::MatrixXd Hf(n, n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) Hf(a, b) = H(free[a], free[b]);
  }
  const int dof = 3 * static_cast<int>(pairs.size()) - n;
  const double variance_factor = dof > 0 ? std::max(1.0, chi2 / dof) : 1.0;
  const Eigen::MatrixXd cov_f = Hf.ldlt().solve(Eigen::MatrixXd::Identity(n, n)) * variance_factor;
  Eigen::Matrix<double, 7, 7> cov = Eigen::Matrix<double, 7, 7>::Zero();
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) cov(free[a], free[b]) = cov_f(a, b);
  }
  return cov;
}

// Per-axis standard deviation of the SfM's reprojection errors (normalized units) from their
// median norm (1.1774 sigma for a 2-D Gaussian), at least `floor`: tracked features have heavy
// tails (drifting tracks), which a least-squares fit would follow.
double RobustFeatureSigma(const std::vector<TrackedFrame>& frames, const SfmResult& sfm, double floor) {
  constexpr double kMedianNormPerSigma = 1.1774;
  std::vector<double> norms;
  for (size_t k = 0; k < frames.size(); ++k) {
    const Pose T_c_c0 = sfm.keyframes[k].T_c0_c.Inverse();
    for (const FeatureObservation& f : frames[k].features) {
      const auto point = sfm.points_c0.find(f.id);
      if (point == sfm.points_c0.end()) continue;
      norms.push_back(((T_c_c0 * point->second).hnormalized() - f.normalized).norm());
    }
  }
  if (norms.empty()) return floor;
  std::nth_element(norms.begin(), norms.begin() + norms.size() / 2, norms.end());
  return std::max(floor, norms[norms.size() / 2] / kMedianNormPerSigma);
}

}  // namespace

StatusOr<std::vector<ImuPreintegration>> PreintegrateKeyframes(const std::vector<CameraKeyframe>& keyframes,
                                                               const ImuBuffer& imu, double td, const ImuNoise& noise,
                                                               const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  std::vector<ImuPreintegration> pims;
  if (keyframes.size() < 2) return pims;
  pims.reserve(keyframes.size() - 1);
  for (size_t k = 0; k + 1 < keyframes.size(); ++k) {
    const double t_begin = CameraToImuTime(keyframes[k].t_cam, td);
    const double t_end = CameraToImuTime(keyframes[k + 1].t_cam, td);
    StatusOr<ImuPreintegration> pim =
        ImuPreintegration::Create(imu.Slice(t_begin, t_end), t_begin, t_end, noise, bg, ba);
    if (!pim.ok()) {
      return Status::Error("keyframe interval " + std::to_string(k) + ": " + pim.status().message());
    }
    pims.push_back(std::move(pim).value());
  }
  return pims;
}

std::vector<Eigen::Vector3d> CameraAngularRates(const std::vector<CameraKeyframe>& keyframes) {
  const size_t n = keyframes.size();
  std::vector<Eigen::Vector3d> rates(n, Eigen::Vector3d::Zero());
  if (n < 2) return rates;
  for (size_t k = 0; k < n; ++k) {
    const size_t a = k == 0 ? 0 : k - 1;
    const size_t b = k + 1 == n ? n - 1 : k + 1;
    const Eigen::Quaterniond q_a_b = keyframes[a].T_c0_c.q().conjugate() * keyframes[b].T_c0_c.q();
    const double dt = keyframes[b].t_cam - keyframes[a].t_cam;
    // The rate is expressed in the frame of keyframe k; the rotation from a to k is small.
    const Eigen::Quaterniond q_k_a = keyframes[k].T_c0_c.q().conjugate() * keyframes[a].T_c0_c.q();
    if (dt > 0.0) rates[k] = q_k_a * (so3::Log(q_a_b) / dt);
  }
  return rates;
}

LinearRotationResult SolveExtrinsicRotationLinear(const std::vector<Eigen::Quaterniond>& q_bi_bj,
                                                  const std::vector<Eigen::Quaterniond>& q_ci_cj,
                                                  double robust_threshold_rad, int reweighting_iterations) {
  CHECK_EQ(q_bi_bj.size(), q_ci_cj.size());
  LinearRotationResult result;
  const int n = static_cast<int>(q_bi_bj.size());
  result.num_pairs = n;
  if (n == 0) return result;
  std::vector<double> weights(n, 1.0);
  std::vector<Eigen::Matrix4d> blocks(n);
  for (int k = 0; k < n; ++k) {
    blocks[k] = LeftMultiplication(PositiveW(q_bi_bj[k])) - RightMultiplication(PositiveW(q_ci_cj[k]));
  }
  for (int iteration = 0; iteration <= reweighting_iterations; ++iteration) {
    Eigen::MatrixXd A(4 * n, 4);
    for (int k = 0; k < n; ++k) A.block<4, 4>(4 * k, 0) = weights[k] * blocks[k];
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
    // Eigen sorts singular values in decreasing order.
    const Eigen::Vector4d x = svd.matrixV().col(3);
    result.q_b_c = Eigen::Quaterniond(x(3), x(0), x(1), x(2)).normalized();
    result.singular_values = svd.singularValues().reverse();
    result.excitation = result.singular_values(1);
    if (iteration == reweighting_iterations) break;
    result.num_downweighted = 0;
    for (int k = 0; k < n; ++k) {
      const Eigen::Quaterniond predicted = result.q_b_c * q_ci_cj[k] * result.q_b_c.conjugate();
      const double r = so3::AngularDistance(predicted, q_bi_bj[k]);
      weights[k] = r < robust_threshold_rad ? 1.0 : robust_threshold_rad / r;
      if (r >= robust_threshold_rad) ++result.num_downweighted;
    }
  }
  return result;
}

GyroAlignmentResult AlignGyroscope(const std::vector<CameraKeyframe>& keyframes, const ImuBuffer& imu,
                                   const ImuNoise& noise, const GyroAlignmentOptions& options,
                                   const GyroAlignmentGuess& guess) {
  GyroAlignmentResult result;
  auto fail = [&result](InitFailure failure, std::string message) {
    result.failure = failure;
    result.message = std::move(message);
    return result;
  };
  if (keyframes.size() < 3) return fail(InitFailure::kTooFewKeyframes, "stage 1 needs at least 3 keyframes");

  SolveState state{guess.q_b_c.normalized(), 0.0, guess.bg};
  double td0 = guess.td;
  bool converged = false;
  std::vector<PairData> pairs;
  for (int round = 0; round <= options.max_td_compensations; ++round) {
    // Keyframes whose shifted stamps the IMU covers.
    int first = 0;
    int last = static_cast<int>(keyframes.size()) - 1;
    while (first <= last && !imu.Covers(CameraToImuTime(keyframes[first].t_cam, td0))) ++first;
    while (last >= first && !imu.Covers(CameraToImuTime(keyframes[last].t_cam, td0))) --last;
    if (last - first + 1 < 3) {
      return fail(InitFailure::kNotEnoughImu, "IMU does not cover 3 keyframes at td = " + std::to_string(td0) + " s");
    }
    const std::vector<CameraKeyframe> used(keyframes.begin() + first, keyframes.begin() + last + 1);
    result.first_keyframe = first;
    result.num_keyframes = static_cast<int>(used.size());
    const std::vector<Eigen::Vector3d> rates = CameraAngularRates(used);

    for (int reintegration = 0; reintegration <= kMaxBiasReintegrations; ++reintegration) {
      StatusOr<std::vector<ImuPreintegration>> pims =
          PreintegrateKeyframes(used, imu, td0, noise, state.bg, Eigen::Vector3d::Zero());
      if (!pims.ok()) return fail(InitFailure::kNotEnoughImu, pims.status().message());
      pairs = MakePairs(used, rates, *pims, options.camera_rotation_sigma_rad);

      if (round == 0 && reintegration == 0 && guess.estimate_rotation) {
        std::vector<Eigen::Quaterniond> q_b;
        std::vector<Eigen::Quaterniond> q_c;
        for (const PairData& pair : pairs) {
          q_b.push_back(pair.measurement.delta_q);
          q_c.push_back(pair.measurement.q_ci_cj);
        }
        result.linear = SolveExtrinsicRotationLinear(q_b, q_c, options.robust_threshold_deg * M_PI / 180.0);
        if (result.linear.excitation < options.min_rotation_excitation) {
          return fail(InitFailure::kNotEnoughRotation, "rotation excitation " +
                                                           std::to_string(result.linear.excitation) + " < " +
                                                           std::to_string(options.min_rotation_excitation));
        }
        if (guess.use_linear_rotation) state.q_b_c = result.linear.q_b_c;
      }

      const Eigen::Vector3d bg_lin = state.bg;
      if (!SolveRotationProblem(pairs, options, guess, &state)) {
        return fail(InitFailure::kRotationAlignmentFailed, "Ceres found no usable solution");
      }
      if ((state.bg - bg_lin).norm() < kBiasReintegrationThreshold) break;
    }
    if (state.bg.norm() > options.max_gyro_bias_rad_s) {
      return fail(InitFailure::kGyroBiasImplausible, "|bg| = " + std::to_string(state.bg.norm()) + " rad/s");
    }
    if (!guess.estimate_td || std::abs(state.dtd) <= options.td_compensation_threshold_s) {
      converged = true;
      break;
    }
    // Huang et al. VI-D: compensate the stamps and align again at the shifted stamps.
    td0 += state.dtd;
    state.dtd = 0.0;
    ++result.td_compensations;
    if (std::abs(td0) > options.max_abs_td_s) {
      return fail(InitFailure::kTimeOffsetImplausible, "|td| = " + std::to_string(std::abs(td0)) + " s");
    }
  }
  if (!converged) {
    return fail(InitFailure::kTimeOffsetNotConverged,
                "time offset still moving after " + std::to_string(options.max_td_compensations) + " compensations");
  }
  result.q_b_c = state.q_b_c;
  result.td = td0 + state.dtd;
  result.bg = state.bg;
  result.covariance = Covariance(pairs, guess, state, &result.rms_residual_rad);
  if (std::abs(result.td) > options.max_abs_td_s) {
    return fail(InitFailure::kTimeOffsetImplausible, "|td| = " + std::to_string(std::abs(result.td)) + " s");
  }
  return result;
}

VisualGyroRefinement RefineWithVisualGyroscope(const std::vector<TrackedFrame>& frames, const SfmResult& sfm,
                                               const GyroAlignmentResult& stage1, const ImuBuffer& imu,
                                               const ImuNoise& noise, double focal_length_px,
                                               const GyroAlignmentOptions& options, const GyroAlignmentGuess& guess) {
  VisualGyroRefinement out;
  const int n = static_cast<int>(sfm.keyframes.size());
  if (n < 2 || static_cast<int>(frames.size()) != n || stage1.num_keyframes < 2) return out;
  // Camera-from-c0 poses (the SfM's bundle-adjustment parameterization) and the points.
  std::vector<Eigen::Matrix<double, 7, 1>> poses(n);
  for (int k = 0; k < n; ++k) {
    const Pose T_c_c0 = sfm.keyframes[k].T_c0_c.Inverse();
    poses[k] << T_c_c0.q().coeffs(), T_c_c0.p();
  }
  std::map<FeatureId, Eigen::Vector3d> points = sfm.points_c0;
  double q_b_c[4] = {stage1.q_b_c.x(), stage1.q_b_c.y(), stage1.q_b_c.z(), stage1.q_b_c.w()};
  double dtd = 0.0;
  double bg[3] = {stage1.bg.x(), stage1.bg.y(), stage1.bg.z()};

  ceres::Problem problem;
  const double sigma = RobustFeatureSigma(frames, sfm, options.min_feature_sigma_px / focal_length_px);
  int num_observations = 0;
  for (int k = 0; k < n; ++k) {
    for (const FeatureObservation& f : frames[k].features) {
      const auto point = points.find(f.id);
      if (point == points.end()) continue;
      problem.AddResidualBlock(new SfmReprojectionFactor(f.normalized, sigma),
                               new ceres::CauchyLoss(options.joint_reprojection_loss_scale), poses[k].data(),
                               poses[k].data() + 4, point->second.data());
      ++num_observations;
    }
  }
  // Rotation residuals at stage 1's compensated stamps and bias.
  const std::vector<CameraKeyframe> used(sfm.keyframes.begin() + stage1.first_keyframe,
                                         sfm.keyframes.begin() + stage1.first_keyframe + stage1.num_keyframes);
  const StatusOr<std::vector<ImuPreintegration>> pims =
      PreintegrateKeyframes(used, imu, stage1.td, noise, stage1.bg, Eigen::Vector3d::Zero());
  if (!pims.ok() || num_observations == 0) return out;
  const std::vector<PairData> pairs = MakePairs(used, CameraAngularRates(used), *pims, 0.0);
  for (size_t k = 0; k < pairs.size(); ++k) {
    const int i = stage1.first_keyframe + static_cast<int>(k);
    problem.AddResidualBlock(new VisualGyroRotationFactor(pairs[k].measurement, pairs[k].sqrt_information),
                             new ceres::HuberLoss(options.huber_threshold), poses[i].data(), poses[i + 1].data(), q_b_c,
                             &dtd, bg);
  }
  if (guess.bg_prior_sigma > 0.0) {
    problem.AddResidualBlock(new GyroBiasPrior(guess.bg, guess.bg_prior_sigma), nullptr, bg);
  }
  for (int k = 0; k < n; ++k) {
    if (!problem.HasParameterBlock(poses[k].data())) continue;
    problem.SetManifold(poses[k].data(), new RightQuaternionManifold());
  }
  // The first camera fixes the gauge; the scale stays free (see the SfM's bundle adjustment).
  problem.SetParameterBlockConstant(poses[0].data());
  problem.SetParameterBlockConstant(poses[0].data() + 4);
  problem.SetManifold(q_b_c, new RightQuaternionManifold());
  if (!guess.estimate_rotation) problem.SetParameterBlockConstant(q_b_c);
  if (!guess.estimate_td) problem.SetParameterBlockConstant(&dtd);

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.max_num_iterations = options.joint_refinement_iterations;
  // The reprojection errors dominate the cost; the extrinsic rotation moves it little.
  solver_options.function_tolerance = 1e-12;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return out;

  // Back to T_c0_c with the reference baseline as unit, as the SfM hands it over.
  std::vector<Pose> T_c0_c(n);
  for (int k = 0; k < n; ++k) {
    T_c0_c[k] = Pose(Eigen::Quaterniond(poses[k].head<4>()).normalized(), poses[k].tail<3>()).Inverse();
  }
  const double baseline = T_c0_c[sfm.reference_keyframe].p().norm();
  if (!(baseline > 0.0)) return out;
  out.keyframes.resize(n);
  for (int k = 0; k < n; ++k) {
    out.keyframes[k].t_cam = sfm.keyframes[k].t_cam;
    out.keyframes[k].T_c0_c = Pose(T_c0_c[k].q(), T_c0_c[k].p() / baseline);
  }
  for (const auto& [id, p] : points) out.points_c0[id] = p / baseline;
  out.q_b_c = Eigen::Quaterniond(q_b_c[3], q_b_c[0], q_b_c[1], q_b_c[2]).normalized();
  out.td = stage1.td + dtd;
  out.bg = Eigen::Vector3d(bg[0], bg[1], bg[2]);
  double sum_sq = 0.0;
  for (int k = 0; k < n; ++k) {
    const Pose T_c_c0 = T_c0_c[k].Inverse();
    for (const FeatureObservation& f : frames[k].features) {
      const auto point = points.find(f.id);
      if (point == points.end()) continue;
      const Eigen::Vector3d pc = T_c_c0 * point->second;
      sum_sq += (pc.hnormalized() - f.normalized).squaredNorm();
    }
  }
  out.reprojection_rms_px = focal_length_px * std::sqrt(sum_sq / num_observations);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.usable = true;
  return out;
}

}  // namespace vio
