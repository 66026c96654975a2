#pragma once
// Scalar coefficients of the SO(3)/SE(3) closed forms as functions of the rotation angle theta (rad).
// Each closed form cancels catastrophically near theta = 0, so below a threshold they are
// evaluated by their Taylor series, whose terms are written in general form below.
// Private to vio_core (not installed).

#include <cmath>

namespace vio::lie_internal {

/// Below this angle the series are used; their truncation error there is far below 1e-16.
constexpr double kSeriesThreshold = 1.0;
constexpr int kSeriesTerms = 12;

/// Sum_n (-1)^n weight(n) theta^(2n) / (2n + first_factorial)!.
template <typename Weight>
double AlternatingFactorialSeries(double theta, int first_factorial, Weight weight) {
  const double theta2 = theta * theta;
  double factorial = 1.0;
  for (int k = 2; k <= first_factorial; ++k) factorial *= k;
  double power = 1.0;  // theta^(2n) with its sign
  double sum = 0.0;
  for (int n = 0; n < kSeriesTerms; ++n) {
    sum += weight(n) * power / factorial;
    power *= -theta2;
    factorial *= (2 * n + first_factorial + 1) * (2 * n + first_factorial + 2);
  }
  return sum;
}

inline double Unit(int /*n*/) { return 1.0; }

/// sin(theta) / theta.
inline double SinOverTheta(double theta) {
  if (theta < kSeriesThreshold) return AlternatingFactorialSeries(theta, 1, Unit);
  return std::sin(theta) / theta;
}

/// (1 - cos(theta)) / theta^2.
inline double OneMinusCosOverTheta2(double theta) {
  if (theta < kSeriesThreshold) return AlternatingFactorialSeries(theta, 2, Unit);
  return (1.0 - std::cos(theta)) / (theta * theta);
}

/// (theta - sin(theta)) / theta^3.
inline double ThetaMinusSinOverTheta3(double theta) {
  if (theta < kSeriesThreshold) return AlternatingFactorialSeries(theta, 3, Unit);
  return (theta - std::sin(theta)) / (theta * theta * theta);
}

/// (theta^2 + 2 cos(theta) - 2) / (2 theta^4), a coefficient of Barfoot's Q matrix.
inline double QCoefficient2(double theta) {
  if (theta < kSeriesThreshold) return AlternatingFactorialSeries(theta, 4, Unit);
  const double theta2 = theta * theta;
  return (theta2 + 2.0 * std::cos(theta) - 2.0) / (2.0 * theta2 * theta2);
}

/// (2 theta - 3 sin(theta) + theta cos(theta)) / (2 theta^5), a coefficient of Barfoot's Q matrix.
inline double QCoefficient3(double theta) {
  if (theta < kSeriesThreshold) {
    return AlternatingFactorialSeries(theta, 5, [](int n) { return static_cast<double>(n + 1); });
  }
  const double theta2 = theta * theta;
  return (2.0 * theta - 3.0 * std::sin(theta) + theta * std::cos(theta)) / (2.0 * theta2 * theta2 * theta);
}

/// (1 - (theta/2) cot(theta/2)) / theta^2, the Hat^2 coefficient of the inverse SO(3) Jacobians.
/// Finite on [0, 2 pi); Log never returns angles above pi.
inline double InverseJacobianCoefficient(double theta) {
  // Series -sum_{n>=1} (-1)^n B_2n theta^(2n-2) / (2n)! with Bernoulli numbers B_2n; below this
  // threshold the first six terms leave an error below 1e-18.
  constexpr double kThreshold = 0.25;
  if (theta < kThreshold) {
    const double t2 = theta * theta;
    return 1.0 / 12.0 +
           t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 +
                                                           t2 * (1.0 / 47900160.0 + t2 * (691.0 / 1307674368000.0)))));
  }
  const double half = 0.5 * theta;
  return (1.0 - half * std::cos(half) / std::sin(half)) / (theta * theta);
}

}  // namespace vio::lie_internal
