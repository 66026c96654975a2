#include "vio/initializer/inertial_alignment.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/SVD>

#include "vio/core/so3.h"

namespace vio {
namespace {

// Consistency factor of the median absolute deviation for a Gaussian.
constexpr double kMadToSigma = 1.4826;

// One keyframe triplet: A x = b (3 rows) with a nominal standard deviation of b.
struct TripletRows {
  Eigen::MatrixXd A;
  Eigen::Vector3d b;
  double sigma = 1.0;
};

struct TripletTerms {
  double dt12, dt23;
  Eigen::Vector3d lambda;  // coefficient of s
  Eigen::Matrix3d phi;     // coefficient of p_b_c
  double beta;             // coefficient of g (times identity)
  Eigen::Vector3d gamma;   // right-hand side at ba = 0
  Eigen::Matrix3d zeta;    // coefficient of ba
  double imu_variance;     // of gamma (isotropic approximation)
  double camera_weight;    // gamma error per unit of camera-position error times s
};

std::vector<Eigen::Matrix3d> BodyRotations(const InertialAlignmentInput& input) {
  std::vector<Eigen::Matrix3d> R;
  const Eigen::Matrix3d R_c_b = input.q_b_c.toRotationMatrix().transpose();
  for (const CameraKeyframe& kf : *input.keyframes) R.emplace_back(kf.T_c0_c.R() * R_c_b);
  return R;
}

std::vector<TripletTerms> MakeTriplets(const InertialAlignmentInput& input) {
  const std::vector<CameraKeyframe>& kfs = *input.keyframes;
  const std::vector<ImuPreintegration>& pims = *input.preintegrations;
  const std::vector<Eigen::Matrix3d> R = BodyRotations(input);
  std::vector<TripletTerms> triplets;
  for (size_t k = 0; k + 2 < kfs.size(); ++k) {
    const ImuPreintegration& p12 = pims[k];
    const ImuPreintegration& p23 = pims[k + 1];
    TripletTerms t;
    t.dt12 = p12.dt();
    t.dt23 = p23.dt();
    const Eigen::Vector3d& c1 = kfs[k].T_c0_c.p();
    const Eigen::Vector3d& c2 = kfs[k + 1].T_c0_c.p();
    const Eigen::Vector3d& c3 = kfs[k + 2].T_c0_c.p();
    t.lambda = (c3 - c2) * t.dt12 - (c2 - c1) * t.dt23;
    t.phi = -((R[k + 2] - R[k + 1]) * t.dt12 - (R[k + 1] - R[k]) * t.dt23);
    t.beta = -0.5 * (t.dt12 * t.dt12 * t.dt23 + t.dt12 * t.dt23 * t.dt23);
    t.gamma = R[k] * (p12.delta_v() * t.dt12 * t.dt23 - p12.delta_p() * t.dt23) + R[k + 1] * p23.delta_p() * t.dt12;
    t.zeta = -(R[k] * (p12.dv_dba() * t.dt12 * t.dt23 - p12.dp_dba() * t.dt23) + R[k + 1] * p23.dp_dba() * t.dt12);
    const double var_v12 = p12.covariance().block<3, 3>(3, 3).trace() / 3.0;
    const double var_p12 = p12.covariance().block<3, 3>(6, 6).trace() / 3.0;
    const double var_p23 = p23.covariance().block<3, 3>(6, 6).trace() / 3.0;
    t.imu_variance = var_v12 * std::pow(t.dt12 * t.dt23, 2) + var_p12 * t.dt23 * t.dt23 + var_p23 * t.dt12 * t.dt12;
    t.camera_weight = std::sqrt(t.dt12 * t.dt12 + std::pow(t.dt12 + t.dt23, 2) + t.dt23 * t.dt23);
    triplets.push_back(t);
  }
  return triplets;
}

// Largest distance of a camera from the first one (SfM units): the scale of position errors.
double WindowExtent(const std::vector<CameraKeyframe>& kfs) {
  double extent = 0.0;
  for (const CameraKeyframe& kf : kfs) extent = std::max(extent, (kf.T_c0_c.p() - kfs.front().T_c0_c.p()).norm());
  return extent;
}

double CameraSigma(const TripletTerms& t, double scale, double extent, const InertialAlignmentOptions& options) {
  const double camera = options.camera_position_sigma_relative * std::abs(scale) * extent * t.camera_weight;
  return std::sqrt(t.imu_variance + camera * camera);
}

struct WeightedSolution {
  Eigen::VectorXd x;
  Eigen::MatrixXd covariance;
  int num_downweighted = 0;
};

// Weighted least squares by SVD with Huber re-weighting on residuals normalized by a robust scale.
// Each triplet's nominal sigma is recomputed from the current scale (it enters the camera term).
WeightedSolution SolveRobust(std::vector<TripletRows>& rows, const std::vector<TripletTerms>& triplets,
                             const std::vector<TripletRows>& priors, int n, double extent,
                             const InertialAlignmentOptions& options) {
  WeightedSolution solution;
  std::vector<double> robust(rows.size(), 1.0);
  const int m = 3 * static_cast<int>(rows.size() + priors.size());
  for (int iteration = 0; iteration <= options.reweighting_iterations; ++iteration) {
    Eigen::MatrixXd A(m, n);
    Eigen::VectorXd b(m);
    int r = 0;
    for (size_t k = 0; k < rows.size(); ++k, r += 3) {
      const double w = std::sqrt(robust[k]) / rows[k].sigma;
      A.middleRows(r, 3) = w * rows[k].A;
      b.segment<3>(r) = w * rows[k].b;
    }
    for (const TripletRows& prior : priors) {
      A.middleRows(r, 3) = prior.A / prior.sigma;
      b.segment<3>(r) = prior.b / prior.sigma;
      r += 3;
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
    solution.x = svd.solve(b);
    // Covariance from the singular values, scaled by the a-posteriori variance factor: the nominal
    // sigmas only weigh the triplets against each other.
    const Eigen::VectorXd& s = svd.singularValues();
    Eigen::VectorXd inv_s2 = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) inv_s2(i) = s(i) > 1e-12 * s(0) ? 1.0 / (s(i) * s(i)) : 1e12;
    const double chi2 = (A * solution.x - b).squaredNorm();
    const int dof = m - n;
    const double variance_factor = dof > 0 ? chi2 / dof : 1.0;
    solution.covariance = svd.matrixV() * inv_s2.asDiagonal() * svd.matrixV().transpose() * variance_factor;
    if (iteration == options.reweighting_iterations) break;

    for (size_t k = 0; k < rows.size(); ++k) rows[k].sigma = CameraSigma(triplets[k], solution.x(0), extent, options);
    std::vector<double> normalized(rows.size());
    for (size_t k = 0; k < rows.size(); ++k)
      normalized[k] = (rows[k].A * solution.x - rows[k].b).norm() / rows[k].sigma;
    std::vector<double> sorted = normalized;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double scale = std::max(kMadToSigma * sorted[sorted.size() / 2], 1e-12);
    solution.num_downweighted = 0;
    for (size_t k = 0; k < rows.size(); ++k) {
      const double u = normalized[k] / scale;
      robust[k] = u <= options.huber_threshold ? 1.0 : options.huber_threshold / u;
      if (u > options.huber_threshold) ++solution.num_downweighted;
    }
  }
  return solution;
}

bool CheckInput(const InertialAlignmentInput& input, InertialAlignmentResult* result) {
  if (input.keyframes == nullptr || input.preintegrations == nullptr ||
      input.preintegrations->size() + 1 != input.keyframes->size()) {
    result->failure = InitFailure::kNotEnoughImu;
    result->message = "need one preintegration per consecutive keyframe pair";
    return false;
  }
  if (input.keyframes->size() < 5) {
    result->failure = InitFailure::kTooFewKeyframes;
    result->message =
        "scale/gravity/translation needs at least 5 keyframes, got " + std::to_string(input.keyframes->size());
    return false;
  }
  return true;
}

}  // namespace

InertialAlignmentResult SolveScaleGravityTranslation(const InertialAlignmentInput& input,
                                                     const InertialAlignmentOptions& options) {
  InertialAlignmentResult result;
  if (!CheckInput(input, &result)) return result;
  const std::vector<TripletTerms> triplets = MakeTriplets(input);
  const bool solve_p = !input.known_p_b_c.has_value();
  const int n = solve_p ? 7 : 4;  // [s, g (3), p_b_c (3)]
  const double extent = WindowExtent(*input.keyframes);
  std::vector<TripletRows> rows;
  for (const TripletTerms& t : triplets) {
    TripletRows row;
    row.A = Eigen::MatrixXd::Zero(3, n);
    row.A.col(0) = t.lambda;
    row.A.block<3, 3>(0, 1) = t.beta * Eigen::Matrix3d::Identity();
    row.b = t.gamma;
    if (solve_p) {
      row.A.block<3, 3>(0, 4) = t.phi;
    } else {
      row.b -= t.phi * *input.known_p_b_c;
    }
    row.sigma = std::sqrt(t.imu_variance);
    rows.push_back(row);
  }
  std::vector<TripletRows> priors;
  if (input.gravity_direction_prior_c0) {
    TripletRows prior;
    prior.A = Eigen::MatrixXd::Zero(3, n);
    prior.A.block<3, 3>(0, 1).setIdentity();
    prior.b = options.gravity_magnitude * input.gravity_direction_prior_c0->normalized();
    prior.sigma = options.gravity_magnitude * input.gravity_prior_sigma_rad;
    priors.push_back(prior);
  }
  const WeightedSolution solution = SolveRobust(rows, triplets, priors, n, extent, options);

  result.num_triplets = static_cast<int>(triplets.size());
  result.num_downweighted = solution.num_downweighted;
  result.scale = solution.x(0);
  result.g_c0 = solution.x.segment<3>(1);
  result.p_b_c = solve_p ? Eigen::Vector3d(solution.x.segment<3>(4)) : *input.known_p_b_c;
  result.scale_variance = solution.covariance(0, 0);
  if (solve_p) result.p_b_c_covariance = solution.covariance.block<3, 3>(4, 4);
  result.gravity_magnitude_unconstrained = result.g_c0.norm();
  if (!(result.scale > 0.0)) {
    result.failure = InitFailure::kScaleNotPositive;
    result.message = "stage 2 scale " + std::to_string(result.scale);
  } else if (std::abs(result.gravity_magnitude_unconstrained - options.gravity_magnitude) >
             options.max_gravity_magnitude_error) {
    result.failure = InitFailure::kGravityMagnitudeImplausible;
    result.message = "stage 2 |g| = " + std::to_string(result.gravity_magnitude_unconstrained) + " m/s^2";
  }
  return result;
}

InertialAlignmentResult RefineScaleGravityTranslation(const InertialAlignmentInput& input,
                                                      const InertialAlignmentResult& stage2,
                                                      const InertialAlignmentOptions& options) {
  InertialAlignmentResult result = stage2;
  result.failure = InitFailure::kNone;
  result.message.clear();
  if (!CheckInput(input, &result)) return result;
  const std::vector<TripletTerms> triplets = MakeTriplets(input);
  const bool solve_p = !input.known_p_b_c.has_value();
  const int n = solve_p ? 9 : 6;  // [s, dth_xy (2), ba (3), p_b_c (3)]
  const double extent = WindowExtent(*input.keyframes);
  const Eigen::Vector3d G_e(0.0, 0.0, -options.gravity_magnitude);
  Eigen::Matrix3d R_c0_e = Eigen::Quaterniond::FromTwoVectors(G_e, stage2.g_c0).toRotationMatrix();
  double scale = stage2.scale;

  for (int iteration = 0; iteration < options.refinement_iterations; ++iteration) {
    const Eigen::Vector3d g0 = R_c0_e * G_e;
    // g = R_c0_e Exp(dth) G_e ~= g0 - R_c0_e [G_e]x dth; the z component of dth has no effect.
    const Eigen::Matrix<double, 3, 2> dg_dth = (-R_c0_e * Hat(G_e)).leftCols<2>();
    std::vector<TripletRows> rows;
    for (const TripletTerms& t : triplets) {
      TripletRows row;
      row.A = Eigen::MatrixXd::Zero(3, n);
      row.A.col(0) = t.lambda;
      row.A.block<3, 2>(0, 1) = t.beta * dg_dth;
      row.A.block<3, 3>(0, 3) = t.zeta;
      row.b = t.gamma - t.beta * g0;
      if (solve_p) {
        row.A.block<3, 3>(0, 6) = t.phi;
      } else {
        row.b -= t.phi * *input.known_p_b_c;
      }
      row.sigma = CameraSigma(t, scale, extent, options);
      rows.push_back(row);
    }
    std::vector<TripletRows> priors;
    if (input.gravity_direction_prior_c0) {
      TripletRows prior;
      prior.A = Eigen::MatrixXd::Zero(3, n);
      prior.A.block<3, 2>(0, 1) = dg_dth;
      prior.b = options.gravity_magnitude * input.gravity_direction_prior_c0->normalized() - g0;
      prior.sigma = options.gravity_magnitude * input.gravity_prior_sigma_rad;
      priors.push_back(prior);
    }
    if (options.accel_bias_prior_sigma > 0.0) {
      TripletRows prior;
      prior.A = Eigen::MatrixXd::Zero(3, n);
      prior.A.block<3, 3>(0, 3).setIdentity();
      prior.b.setZero();
      prior.sigma = options.accel_bias_prior_sigma;
      priors.push_back(prior);
    }
    const WeightedSolution solution = SolveRobust(rows, triplets, priors, n, extent, options);
    scale = solution.x(0);
    const Eigen::Vector3d dth(solution.x(1), solution.x(2), 0.0);
    R_c0_e = R_c0_e * so3::Exp(dth);
    result.scale = scale;
    result.ba = solution.x.segment<3>(3);
    result.p_b_c = solve_p ? Eigen::Vector3d(solution.x.segment<3>(6)) : *input.known_p_b_c;
    result.scale_variance = solution.covariance(0, 0);
    result.gravity_covariance = solution.covariance.block<2, 2>(1, 1);
    result.ba_covariance = solution.covariance.block<3, 3>(3, 3);
    if (solve_p) result.p_b_c_covariance = solution.covariance.block<3, 3>(6, 6);
    result.num_triplets = static_cast<int>(triplets.size());
    result.num_downweighted = solution.num_downweighted;
  }
  result.g_c0 = R_c0_e * G_e;
  if (!(result.scale > 0.0)) {
    result.failure = InitFailure::kScaleNotPositive;
    result.message = "stage 3 scale " + std::to_string(result.scale);
  } else if (result.ba.norm() > options.max_accel_bias) {
    result.failure = InitFailure::kAccelBiasImplausible;
    result.message = "|ba| = " + std::to_string(result.ba.norm()) + " m/s^2";
  }
  return result;
}

std::vector<Eigen::Vector3d> RecoverVelocities(const InertialAlignmentInput& input,
                                               const InertialAlignmentResult& estimate) {
  const std::vector<CameraKeyframe>& kfs = *input.keyframes;
  const std::vector<ImuPreintegration>& pims = *input.preintegrations;
  const std::vector<Eigen::Matrix3d> R = BodyRotations(input);
  std::vector<Eigen::Vector3d> p(kfs.size());
  for (size_t k = 0; k < kfs.size(); ++k) p[k] = estimate.scale * kfs[k].T_c0_c.p() - R[k] * estimate.p_b_c;
  std::vector<Eigen::Vector3d> v(kfs.size(), Eigen::Vector3d::Zero());
  if (kfs.size() < 2) return v;
  const Eigen::Vector3d& g = estimate.g_c0;
  for (size_t k = 0; k + 1 < kfs.size(); ++k) {
    const double dt = pims[k].dt();
    const Eigen::Vector3d dp = pims[k].CorrectedDeltaP(pims[k].linearization_bg(), estimate.ba);
    v[k] = (p[k + 1] - p[k] - 0.5 * g * dt * dt - R[k] * dp) / dt;
  }
  const size_t last = kfs.size() - 1;
  const ImuPreintegration& pim = pims[last - 1];
  v[last] = v[last - 1] + g * pim.dt() + R[last - 1] * pim.CorrectedDeltaV(pim.linearization_bg(), estimate.ba);
  return v;
}

Eigen::Quaterniond GravityAlignedRotation(const Eigen::Vector3d& g_c0, const Eigen::Matrix3d& R_c0_b0) {
  const Eigen::Quaterniond tilt = Eigen::Quaterniond::FromTwoVectors(g_c0, Eigen::Vector3d(0.0, 0.0, -1.0));
  const Eigen::Vector3d x_w = tilt * (R_c0_b0 * Eigen::Vector3d::UnitX());
  const double yaw = std::atan2(x_w.y(), x_w.x());
  return (Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * tilt).normalized();
}

}  // namespace vio
