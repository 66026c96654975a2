#include "vio/msckf/update.h"

#include <cmath>

#include <glog/logging.h>
#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace vio::msckf {
namespace {

/// Regularized lower incomplete gamma P(a, x): series for x < a + 1, else continued fraction
/// (Lentz), both to machine precision.
double RegularizedGammaP(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefix = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(log_prefix);
  }
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefix) * h;
}

}  // namespace

void ProjectOutFeature(const Eigen::MatrixXd& H_f, Eigen::MatrixXd* H_x, Eigen::VectorXd* r) {
  const Eigen::Index m = H_f.rows();
  const Eigen::Index k = H_f.cols();
  CHECK_GT(m, k);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(H_f);
  const Eigen::MatrixXd rotated_H = qr.householderQ().adjoint() * (*H_x);
  const Eigen::VectorXd rotated_r = qr.householderQ().adjoint() * (*r);
  *H_x = rotated_H.bottomRows(m - k);
  *r = rotated_r.tail(m - k);
}

double MahalanobisSquared(const Eigen::MatrixXd& H, const Eigen::VectorXd& r, const Eigen::MatrixXd& P, double sigma) {
  Eigen::MatrixXd S = H * P * H.transpose();
  S.diagonal().array() += sigma * sigma;
  return r.dot(S.ldlt().solve(r));
}

void CompressMeasurement(Eigen::MatrixXd* H, Eigen::VectorXd* r) {
  const Eigen::Index n = H->cols();
  if (H->rows() <= n) return;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(*H);
  const Eigen::VectorXd rotated_r = qr.householderQ().adjoint() * (*r);
  *H = qr.matrixQR().topRows(n).triangularView<Eigen::Upper>();
  *r = rotated_r.head(n);
}

Eigen::VectorXd EkfUpdate(const Eigen::MatrixXd& H, const Eigen::VectorXd& r, double sigma, Eigen::MatrixXd* P) {
  const Eigen::MatrixXd PHt = (*P) * H.transpose();
  Eigen::MatrixXd S = H * PHt;
  S.diagonal().array() += sigma * sigma;
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  const Eigen::MatrixXd K = llt.solve(PHt.transpose()).transpose();
  *P -= K * PHt.transpose();
  *P = 0.5 * (*P + P->transpose());
  return K * r;
}

double ChiSquareQuantile(double probability, int dof) {
  CHECK(probability > 0.0 && probability < 1.0);
  CHECK_GT(dof, 0);
  const double a = 0.5 * dof;
  double lo = 0.0;
  double hi = dof + 20.0 * std::sqrt(2.0 * dof) + 20.0;
  while (RegularizedGammaP(a, 0.5 * hi) < probability) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-10 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (RegularizedGammaP(a, 0.5 * mid) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace vio::msckf
