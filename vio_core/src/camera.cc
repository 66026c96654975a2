#include "vio/core/camera.h"

#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace vio {
namespace {

constexpr int kNumParams = 8;
// Indices shared by both models; the distortion coefficients follow from kFirstDistortion on.
constexpr int kFx = 0;
constexpr int kFy = 1;
constexpr int kCx = 2;
constexpr int kCy = 3;
constexpr int kFirstDistortion = 4;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Unprojection is accepted when the distortion residual on the normalized image plane is below
// this; iterations continue to kTargetResidual so that accepted results are near machine precision.
constexpr double kAcceptedResidual = 1e-10;
constexpr double kTargetResidual = 1e-15;
constexpr int kMaxIterations = 50;

using ParamNames = std::array<const char*, kNumParams>;

const ParamNames& NamesOf(CameraModelType type) {
  static constexpr ParamNames kRadtan = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"};
  static constexpr ParamNames kKannalaBrandt = {"fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"};
  return type == CameraModelType::kPinholeRadtan ? kRadtan : kKannalaBrandt;
}

// ---------------------------------------------------------------------------------------------
// Pinhole + radial-tangential (OpenCV / Kalibr "radtan"):
//   r2 = x^2 + y^2, radial = 1 + k1 r2 + k2 r2^2,
//   xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2),  yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y,
//   u = fx xd + cx,  v = fy yd + cy.
class PinholeRadtan final : public CameraModel {
 public:
  PinholeRadtan(int width, int height, Eigen::VectorXd params) : CameraModel(width, height, std::move(params)) {
    OnParamsChanged();
  }

  CameraModelType type() const override { return CameraModelType::kPinholeRadtan; }
  std::unique_ptr<CameraModel> Clone() const override { return std::make_unique<PinholeRadtan>(*this); }

  bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv, Jacobian2x3* d_uv_d_point,
               Jacobian2xN* d_uv_d_params) const override {
    if (!(p_c.z() > 0.0)) return false;
    const Eigen::Vector2d xy = p_c.head<2>() / p_c.z();
    if (!(xy.squaredNorm() <= max_r2_)) return false;
    Eigen::Matrix2d d_xd_d_xy;
    const Eigen::Vector2d xd = Distort(xy, &d_xd_d_xy);
    const double fx = params_[kFx];
    const double fy = params_[kFy];
    const Eigen::Vector2d result(fx * xd.x() + params_[kCx], fy * xd.y() + params_[kCy]);
    if (!result.allFinite()) return false;
    *uv = result;
    if (d_uv_d_point != nullptr) {
      const double inv_z = 1.0 / p_c.z();
      Eigen::Matrix<double, 2, 3> d_xy_d_point;
      d_xy_d_point << inv_z, 0.0, -xy.x() * inv_z,  //
          0.0, inv_z, -xy.y() * inv_z;
      *d_uv_d_point = Eigen::Vector2d(fx, fy).asDiagonal() * d_xd_d_xy * d_xy_d_point;
    }
    if (d_uv_d_params != nullptr) {
      const double x = xy.x();
      const double y = xy.y();
      const double r2 = xy.squaredNorm();
      d_uv_d_params->setZero(2, kNumParams);
      d_uv_d_params->row(0) << xd.x(), 0.0, 1.0, 0.0, fx * x * r2, fx * x * r2 * r2, fx * 2.0 * x * y,
          fx * (r2 + 2.0 * x * x);
      d_uv_d_params->row(1) << 0.0, xd.y(), 0.0, 1.0, fy * y * r2, fy * y * r2 * r2, fy * (r2 + 2.0 * y * y),
          fy * 2.0 * x * y;
    }
    return true;
  }

  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing) const override {
    const Eigen::Vector2d target((uv.x() - params_[kCx]) / params_[kFx], (uv.y() - params_[kCy]) / params_[kFy]);
    if (!target.allFinite()) return false;
    Eigen::Vector2d xy;
    if (!Undistort(target, &xy)) return false;
    *bearing = xy.homogeneous().normalized();
    return true;
  }

 private:
  void OnParamsChanged() override { max_r2_ = MonotonicRadiusSquared(); }

  // The radial map r -> r (1 + k1 r^2 + k2 r^4) is monotonic while its derivative
  // 1 + 3 k1 s + 5 k2 s^2 (s = r^2) stays positive: up to its smallest positive root.
  double MonotonicRadiusSquared() const {
    const double a = 5.0 * params_[kFirstDistortion + 1];
    const double b = 3.0 * params_[kFirstDistortion];
    double smallest = kInfinity;
    if (a == 0.0) {
      if (b < 0.0) smallest = -1.0 / b;
      return smallest;
    }
    const double discriminant = b * b - 4.0 * a;
    if (discriminant < 0.0) return smallest;
    // Numerically stable pair of roots of a s^2 + b s + 1.
    const double q = -0.5 * (b + std::copysign(std::sqrt(discriminant), b));
    for (double root : {q / a, q != 0.0 ? 1.0 / q : kInfinity}) {
      if (root > 0.0 && root < smallest) smallest = root;
    }
    return smallest;
  }

  Eigen::Vector2d Distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* d_xd_d_xy) const {
    const double k1 = params_[kFirstDistortion];
    const double k2 = params_[kFirstDistortion + 1];
    const double p1 = params_[kFirstDistortion + 2];
    const double p2 = params_[kFirstDistortion + 3];
    const double x = xy.x();
    const double y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + k2 * r2);
    Eigen::Vector2d xd(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                       y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
    // d radial / d r2
    const double d_radial = k1 + 2.0 * k2 * r2;
    const double cross = 2.0 * x * y * d_radial + 2.0 * p1 * x + 2.0 * p2 * y;
    *d_xd_d_xy << radial + 2.0 * x * x * d_radial + 2.0 * p1 * y + 6.0 * p2 * x, cross,  //
        cross, radial + 2.0 * y * y * d_radial + 6.0 * p1 * y + 2.0 * p2 * x;
    return xd;
  }

  // Newton's method on the 2-D distortion, with step halving so that the residual never grows.
  bool Undistort(const Eigen::Vector2d& target, Eigen::Vector2d* xy_out) const {
    Eigen::Vector2d xy = target;
    Eigen::Matrix2d jac;
    Eigen::Vector2d residual = target - Distort(xy, &jac);
    for (int iteration = 0; iteration < kMaxIterations && residual.norm() > kTargetResidual; ++iteration) {
      if (!(jac.determinant() > 0.0)) return false;  // folded over: outside the invertible domain
      Eigen::Vector2d step = jac.inverse() * residual;
      Eigen::Matrix2d candidate_jac;
      Eigen::Vector2d candidate = target - Distort(xy + step, &candidate_jac);
      while (!(candidate.norm() < residual.norm()) && step.norm() > kTargetResidual) {
        step *= 0.5;
        candidate = target - Distort(xy + step, &candidate_jac);
      }
      if (!(candidate.norm() < residual.norm())) break;  // no further progress possible in doubles
      xy += step;
      residual = candidate;
      jac = candidate_jac;
    }
    if (!(residual.norm() <= kAcceptedResidual) || !(xy.squaredNorm() <= max_r2_)) return false;
    *xy_out = xy;
    return true;
  }

  double max_r2_ = kInfinity;
};

// ---------------------------------------------------------------------------------------------
// Kannala-Brandt equidistant (Kalibr "equidistant", OpenCV fisheye):
//   theta = atan2(r, z) with r = |(x, y)|, theta_d = theta (1 + k1 th^2 + k2 th^4 + k3 th^6 + k4 th^8),
//   u = fx theta_d x / r + cx,  v = fy theta_d y / r + cy.
// The valid domain is z > 0 and theta below the first turning point of theta_d(theta).
class KannalaBrandt final : public CameraModel {
 public:
  KannalaBrandt(int width, int height, Eigen::VectorXd params) : CameraModel(width, height, std::move(params)) {
    OnParamsChanged();
  }

  CameraModelType type() const override { return CameraModelType::kKannalaBrandt; }
  std::unique_ptr<CameraModel> Clone() const override { return std::make_unique<KannalaBrandt>(*this); }

  bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv, Jacobian2x3* d_uv_d_point,
               Jacobian2xN* d_uv_d_params) const override {
    const double X = p_c.x();
    const double Y = p_c.y();
    const double Z = p_c.z();
    if (!(Z > 0.0)) return false;
    const double r = std::hypot(X, Y);
    const double theta = std::atan2(r, Z);
    if (!(theta < max_theta_)) return false;
    double d_theta_d;
    const double theta_d = DistortedAngle(theta, &d_theta_d);

    // m = theta_d / r and theta / r; near the axis (t = r / z -> 0) by their series in t.
    constexpr double kNearAxis = 1e-6;
    const double t = r / Z;
    const double k1 = params_[kFirstDistortion];
    double m;
    double theta_over_r;
    double g;  // d m / d X = X g, d m / d Y = Y g
    const double rz2 = r * r + Z * Z;
    if (t < kNearAxis) {
      m = (1.0 + (k1 - 1.0 / 3.0) * t * t) / Z;
      theta_over_r = (1.0 - t * t / 3.0) / Z;
      g = (2.0 * k1 - 2.0 / 3.0) / (Z * Z * Z);
    } else {
      m = theta_d / r;
      theta_over_r = theta / r;
      g = (d_theta_d * Z / rz2 - m) / (r * r);
    }
    const double fx = params_[kFx];
    const double fy = params_[kFy];
    const Eigen::Vector2d result(fx * m * X + params_[kCx], fy * m * Y + params_[kCy]);
    if (!result.allFinite()) return false;
    *uv = result;
    if (d_uv_d_point != nullptr) {
      const double dm_dz = -d_theta_d / rz2;
      *d_uv_d_point << fx * (m + X * X * g), fx * X * Y * g, fx * X * dm_dz,  //
          fy * X * Y * g, fy * (m + Y * Y * g), fy * Y * dm_dz;
    }
    if (d_uv_d_params != nullptr) {
      d_uv_d_params->setZero(2, kNumParams);
      (*d_uv_d_params)(0, kFx) = m * X;
      (*d_uv_d_params)(1, kFy) = m * Y;
      (*d_uv_d_params)(0, kCx) = 1.0;
      (*d_uv_d_params)(1, kCy) = 1.0;
      const double theta2 = theta * theta;
      double power = theta2;  // d theta_d / d k_i = theta^(2i+1) = theta * theta^(2i)
      for (int i = 0; i < 4; ++i) {
        (*d_uv_d_params)(0, kFirstDistortion + i) = fx * X * theta_over_r * power;
        (*d_uv_d_params)(1, kFirstDistortion + i) = fy * Y * theta_over_r * power;
        power *= theta2;
      }
    }
    return true;
  }

  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing) const override {
    const Eigen::Vector2d md((uv.x() - params_[kCx]) / params_[kFx], (uv.y() - params_[kCy]) / params_[kFy]);
    if (!md.allFinite()) return false;
    const double theta_d = md.norm();
    if (theta_d == 0.0) {
      *bearing = Eigen::Vector3d::UnitZ();
      return true;
    }
    double theta;
    if (!(theta_d < max_theta_d_) || !SolveAngle(theta_d, &theta)) return false;
    const Eigen::Vector2d xy = (std::sin(theta) / theta_d) * md;
    *bearing = Eigen::Vector3d(xy.x(), xy.y(), std::cos(theta)).normalized();
    return true;
  }

 private:
  void OnParamsChanged() override {
    max_theta_ = MonotonicAngle();
    double unused;
    max_theta_d_ = DistortedAngle(max_theta_, &unused);
  }

  double DistortedAngle(double theta, double* derivative) const {
    const double t2 = theta * theta;
    const double k1 = params_[kFirstDistortion];
    const double k2 = params_[kFirstDistortion + 1];
    const double k3 = params_[kFirstDistortion + 2];
    const double k4 = params_[kFirstDistortion + 3];
    *derivative = 1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4)));
    return theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))));
  }

  // First angle in (0, pi/2] where d theta_d / d theta reaches zero (pi/2 when it never does):
  // a scan fine enough for any real lens, refined by bisection.
  double MonotonicAngle() const {
    constexpr double kHalfPi = 1.57079632679489661923;
    constexpr int kScanSteps = 512;
    constexpr int kBisections = 60;
    double derivative;
    double previous = 0.0;
    for (int i = 1; i <= kScanSteps; ++i) {
      const double theta = kHalfPi * i / kScanSteps;
      DistortedAngle(theta, &derivative);
      if (derivative <= 0.0) {
        double lo = previous;
        double hi = theta;
        for (int b = 0; b < kBisections; ++b) {
          const double mid = 0.5 * (lo + hi);
          DistortedAngle(mid, &derivative);
          (derivative > 0.0 ? lo : hi) = mid;
        }
        return lo;
      }
      previous = theta;
    }
    return kHalfPi;
  }

  // Newton's method on theta_d(theta) = target inside the bracket [0, max_theta_], where the
  // map is monotonic; a step leaving the bracket is replaced by bisection.
  bool SolveAngle(double target, double* theta_out) const {
    double lo = 0.0;
    double hi = max_theta_;
    // theta_d ~= theta for the mild distortion of real lenses: a good first guess.
    double theta = target < hi ? target : 0.5 * hi;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
      double derivative;
      const double residual = DistortedAngle(theta, &derivative) - target;
      if (std::abs(residual) <= kTargetResidual) break;
      (residual > 0.0 ? hi : lo) = theta;
      double next = theta - residual / derivative;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (next == theta) break;
      theta = next;
    }
    double unused;
    if (!(std::abs(DistortedAngle(theta, &unused) - target) <= kAcceptedResidual)) return false;
    *theta_out = theta;
    return true;
  }

  double max_theta_ = 0.0;
  double max_theta_d_ = 0.0;
};

std::string ListOfModelNames() {
  return ToString(CameraModelType::kPinholeRadtan) + ", " + ToString(CameraModelType::kKannalaBrandt);
}

Status ValidateCameraInput(CameraModelType type, int width, int height, const Eigen::VectorXd& params) {
  const std::string prefix = "camera model " + ToString(type) + ": ";
  if (width <= 0 || height <= 0) {
    return Status::Error(prefix + "image width and height must be > 0, got width=" + std::to_string(width) +
                         " height=" + std::to_string(height));
  }
  const ParamNames& names = NamesOf(type);
  if (params.size() != kNumParams) {
    std::ostringstream expected;
    for (const char* name : names) expected << ' ' << name;
    return Status::Error(prefix + "expects " + std::to_string(kNumParams) + " parameters (" + expected.str().substr(1) +
                         "), got " + std::to_string(params.size()));
  }
  for (int i = 0; i < kNumParams; ++i) {
    if (!std::isfinite(params[i])) {
      return Status::Error(prefix + "parameter " + names[i] + " is not finite");
    }
  }
  for (int i : {kFx, kFy}) {
    if (!(params[i] > 0.0)) {
      std::ostringstream message;
      message << prefix << "focal length " << names[i] << " must be > 0, got " << params[i];
      return Status::Error(message.str());
    }
  }
  return Status::Ok();
}

}  // namespace

std::string ToString(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinholeRadtan: return "pinhole-radtan";
    case CameraModelType::kKannalaBrandt: return "kannala-brandt";
  }
  LOG(FATAL) << "invalid CameraModelType " << static_cast<int>(type);
  return {};
}

StatusOr<CameraModelType> CameraModelTypeFromString(const std::string& name) {
  for (CameraModelType type : {CameraModelType::kPinholeRadtan, CameraModelType::kKannalaBrandt}) {
    if (name == ToString(type)) return type;
  }
  return Status::Error("unknown camera model '" + name + "'; valid names: " + ListOfModelNames());
}

StatusOr<std::unique_ptr<CameraModel>> CameraModel::Create(CameraModelType type, int width, int height,
                                                           const Eigen::VectorXd& params) {
  if (type != CameraModelType::kPinholeRadtan && type != CameraModelType::kKannalaBrandt) {
    return Status::Error("invalid camera model type " + std::to_string(static_cast<int>(type)) +
                         "; valid models: " + ListOfModelNames());
  }
  if (Status status = ValidateCameraInput(type, width, height, params); !status.ok()) return status;
  std::unique_ptr<CameraModel> model;
  if (type == CameraModelType::kPinholeRadtan) {
    model = std::make_unique<PinholeRadtan>(width, height, params);
  } else {
    model = std::make_unique<KannalaBrandt>(width, height, params);
  }
  return model;
}

void CameraModel::set_params(const Eigen::VectorXd& params) {
  CHECK_EQ(params.size(), params_.size()) << "set_params must keep the parameter count of " << ToString(type());
  params_ = params;
  OnParamsChanged();
}

bool CameraModel::PixelToNormalized(const Eigen::Vector2d& uv, Eigen::Vector2d* xy) const {
  Eigen::Vector3d bearing;
  if (!Unproject(uv, &bearing) || !(bearing.z() > 0.0)) return false;
  *xy = bearing.head<2>() / bearing.z();
  return true;
}

}  // namespace vio
