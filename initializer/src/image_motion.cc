#include "vio/initializer/image_motion.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "vio/core/parallax.h"
#include "vio/core/stats.h"

namespace vio {
namespace {

constexpr int kNumParameters = 8;
// Median residual norm of a 2-D Gaussian with unit per-axis deviation (sqrt(2 ln 2)).
constexpr double kMedianNormPerSigma = 1.1774;
// Huber threshold on the residual norm, in per-axis standard deviations.
constexpr double kHuberSigmas = 2.5;
constexpr int kReweightingIterations = 3;

// The two rows of the field's design matrix at (x, y): [u; v] = rows * a.
Eigen::Matrix<double, 2, kNumParameters> FieldRows(const Eigen::Vector2d& p) {
  const double x = p.x(), y = p.y();
  Eigen::Matrix<double, 2, kNumParameters> rows;
  rows << 1, x, y, 0, 0, 0, x * x, x * y, 0, 0, 0, 1, x, y, x * y, y * y;
  return rows;
}

double RobustSigma(const std::vector<double>& norms) {
  return norms.empty() ? 0.0 : Median(norms) / kMedianNormPerSigma;
}

}  // namespace

ImageMotion MeasureImageMotion(const TrackedFrame& older, const TrackedFrame& newer) {
  ImageMotion out;
  std::vector<Eigen::Vector2d> points, flows;
  ForEachCommonFeature(older, newer, [&](const FeatureObservation& a, const FeatureObservation& b) {
    points.push_back(a.normalized);
    flows.emplace_back(b.normalized - a.normalized);
  });
  const int n = static_cast<int>(points.size());
  out.num_common = n;
  if (n < kNumParameters) return out;

  std::vector<double> weights(n, 1.0);
  Eigen::Matrix<double, kNumParameters, 1> a = Eigen::Matrix<double, kNumParameters, 1>::Zero();
  std::vector<double> norms(n);
  double sigma = 0.0;
  for (int iteration = 0; iteration <= kReweightingIterations; ++iteration) {
    Eigen::Matrix<double, kNumParameters, kNumParameters> H =
        Eigen::Matrix<double, kNumParameters, kNumParameters>::Zero();
    Eigen::Matrix<double, kNumParameters, 1> b = Eigen::Matrix<double, kNumParameters, 1>::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Matrix<double, 2, kNumParameters> A = FieldRows(points[i]);
      H += weights[i] * A.transpose() * A;
      b += weights[i] * A.transpose() * flows[i];
    }
    // Features bunched on a line leave the quadratic terms unobserved: LDLT's pseudo-solution keeps
    // the observable part and the noise bookkeeping below still holds for it.
    a = H.ldlt().solve(b);
    for (int i = 0; i < n; ++i) norms[i] = (flows[i] - FieldRows(points[i]) * a).norm();
    sigma = RobustSigma(norms);
    if (!(sigma > 0.0)) break;  // noiseless: every feature fits exactly
    for (int i = 0; i < n; ++i) {
      weights[i] = norms[i] <= kHuberSigmas * sigma ? 1.0 : kHuberSigmas * sigma / norms[i];
    }
  }
  // Mean squared field displacement; its expected noise part is (parameters) * sigma^2 / n.
  double field_sq = 0.0;
  for (int i = 0; i < n; ++i) field_sq += (FieldRows(points[i]) * a).squaredNorm();
  field_sq /= n;
  out.valid = true;
  out.residual_sigma = sigma;
  out.motion_rms = std::sqrt(std::max(0.0, field_sq - kNumParameters * sigma * sigma / n));
  return out;
}

}  // namespace vio
