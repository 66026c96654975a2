#pragma once
// The linear algebra of the MSCKF update: the feature's left null-space projection (Eckenhoff et
// al. eq. 17-19), the chi-square gate, the measurement compression by QR and the EKF update.
// Every residual here has isotropic noise sigma^2 I, which the orthonormal projections keep.

#include <Eigen/Core>

namespace vio::msckf {

/// r = H_x dx + H_f dp_f + n  ->  r' = H_x' dx + n' with the rows of H_f's left null space
/// (Householder QR of H_f; the first H_f.cols() rotated rows are dropped). In place.
void ProjectOutFeature(const Eigen::MatrixXd& H_f, Eigen::MatrixXd* H_x, Eigen::VectorXd* r);

/// Squared Mahalanobis distance r^T (H P H^T + sigma^2 I)^-1 r.
double MahalanobisSquared(const Eigen::MatrixXd& H, const Eigen::VectorXd& r, const Eigen::MatrixXd& P, double sigma);

/// When H has more rows than columns, replaces (H, r) by (R, Q^T r) of H's thin QR: the same
/// information in H.cols() rows. In place.
void CompressMeasurement(Eigen::MatrixXd* H, Eigen::VectorXd* r);

/// EKF update of covariance P with (H, r, sigma^2 I); returns the error-state correction.
/// P stays symmetric.
Eigen::VectorXd EkfUpdate(const Eigen::MatrixXd& H, const Eigen::VectorXd& r, double sigma, Eigen::MatrixXd* P);

/// Quantile of the chi-square distribution with `dof` degrees of freedom at `probability`
/// (bisection on the regularized lower incomplete gamma function, relative accuracy 1e-10).
double ChiSquareQuantile(double probability, int dof);

}  // namespace vio::msckf
