#pragma once
// Central-difference Jacobians for checking analytic ones in the core tests.

#include <functional>

#include <Eigen/Core>

namespace vio::test {

/// d f / d x at x by central differences with step h; f maps R^n to R^m.
inline Eigen::MatrixXd NumericJacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                       const Eigen::VectorXd& x, double h = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd jac(f0.size(), x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd plus = x;
    Eigen::VectorXd minus = x;
    plus[i] += h;
    minus[i] -= h;
    jac.col(i) = (f(plus) - f(minus)) / (2.0 * h);
  }
  return jac;
}

}  // namespace vio::test
