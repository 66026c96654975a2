#include "vio/msckf/triangulation.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace vio::msckf {
namespace {

constexpr double kInitialDamping = 1e-3;
/// Gauss-Newton stops when the step of (alpha, beta, rho) is below this.
constexpr double kStepTolerance = 1e-10;

/// Point in the anchor frame: the midpoint of the rays (least squares on the rays' orthogonal
/// complements), in the anchor camera frame.
std::optional<Eigen::Vector3d> LinearPoint(const std::vector<TriangulationView>& views, const Pose& T_a_w,
                                           double min_angle_rad) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> rays;
  for (const TriangulationView& v : views) {
    Eigen::Vector3d bearing_c;
    if (!v.camera->Unproject(v.pixel, &bearing_c)) continue;
    const Pose T_a_c = T_a_w * v.T_w_c;
    const Eigen::Vector3d ray = (T_a_c.q() * bearing_c).normalized();
    const Eigen::Matrix3d M = Eigen::Matrix3d::Identity() - ray * ray.transpose();
    A += M;
    b += M * T_a_c.p();
    rays.push_back(ray);
  }
  if (rays.size() < 2) return std::nullopt;
  double max_angle = 0.0;
  for (const Eigen::Vector3d& ray : rays) {
    max_angle = std::max(max_angle, std::acos(std::clamp(ray.dot(rays.front()), -1.0, 1.0)));
  }
  if (max_angle < min_angle_rad) return std::nullopt;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d p = ldlt.solve(b);
  if (!p.allFinite()) return std::nullopt;
  return p;
}

/// Anchored inverse depth (alpha, beta, rho) -> point in the anchor frame, with its Jacobian.
Eigen::Vector3d AnchorPoint(const Eigen::Vector3d& abr, Eigen::Matrix3d* d_p_d_abr) {
  const double rho = abr.z();
  Eigen::Vector3d p(abr.x() / rho, abr.y() / rho, 1.0 / rho);
  if (d_p_d_abr != nullptr) {
    *d_p_d_abr << 1.0 / rho, 0.0, -abr.x() / (rho * rho),  //
        0.0, 1.0 / rho, -abr.y() / (rho * rho),            //
        0.0, 0.0, -1.0 / (rho * rho);
  }
  return p;
}

/// Sum of squared pixel errors, gradient system (J^T J, J^T r) and the largest error; false when a
/// view cannot project the point.
bool Evaluate(const std::vector<TriangulationView>& views, const std::vector<Pose>& T_c_a, const Eigen::Vector3d& abr,
              double* cost, double* max_error, Eigen::Matrix3d* JtJ, Eigen::Vector3d* Jtr) {
  Eigen::Matrix3d d_p_d_abr;
  const Eigen::Vector3d p_a = AnchorPoint(abr, &d_p_d_abr);
  *cost = 0.0;
  *max_error = 0.0;
  if (JtJ != nullptr) JtJ->setZero();
  if (Jtr != nullptr) Jtr->setZero();
  for (size_t k = 0; k < views.size(); ++k) {
    const Eigen::Vector3d p_c = T_c_a[k] * p_a;
    Eigen::Vector2d uv;
    CameraModel::Jacobian2x3 d_uv_d_pc;
    if (!views[k].camera->Project(p_c, &uv, &d_uv_d_pc)) return false;
    const Eigen::Vector2d r = uv - views[k].pixel;
    *cost += r.squaredNorm();
    *max_error = std::max(*max_error, r.norm());
    if (JtJ != nullptr) {
      const Eigen::Matrix<double, 2, 3> J = d_uv_d_pc * T_c_a[k].R() * d_p_d_abr;
      *JtJ += J.transpose() * J;
      *Jtr += J.transpose() * r;
    }
  }
  return true;
}

}  // namespace

std::optional<Eigen::Vector3d> Triangulate(const std::vector<TriangulationView>& views,
                                           const TriangulationOptions& options) {
  if (views.size() < 2) return std::nullopt;
  const Pose T_a_w = views.front().T_w_c.Inverse();
  const std::optional<Eigen::Vector3d> initial = LinearPoint(views, T_a_w, options.min_angle_deg * M_PI / 180.0);
  if (!initial || initial->z() < options.min_depth_m) return std::nullopt;
  std::vector<Pose> T_c_a;
  T_c_a.reserve(views.size());
  for (const TriangulationView& v : views) T_c_a.push_back(v.T_w_c.Inverse() * views.front().T_w_c);

  Eigen::Vector3d abr(initial->x() / initial->z(), initial->y() / initial->z(), 1.0 / initial->z());
  double cost = 0.0;
  double max_error = 0.0;
  Eigen::Matrix3d JtJ;
  Eigen::Vector3d Jtr;
  if (!Evaluate(views, T_c_a, abr, &cost, &max_error, &JtJ, &Jtr)) return std::nullopt;
  double damping = kInitialDamping;
  for (int it = 0; it < options.max_iterations; ++it) {
    Eigen::Matrix3d A = JtJ;
    A.diagonal() *= 1.0 + damping;
    const Eigen::Vector3d step = A.ldlt().solve(-Jtr);
    if (!step.allFinite()) break;
    const Eigen::Vector3d candidate = abr + step;
    double new_cost = 0.0;
    double new_max = 0.0;
    Eigen::Matrix3d new_JtJ;
    Eigen::Vector3d new_Jtr;
    if (candidate.z() > 0.0 && Evaluate(views, T_c_a, candidate, &new_cost, &new_max, &new_JtJ, &new_Jtr) &&
        new_cost < cost) {
      abr = candidate;
      cost = new_cost;
      max_error = new_max;
      JtJ = new_JtJ;
      Jtr = new_Jtr;
      damping *= 0.1;
      if (step.norm() < kStepTolerance) break;
    } else {
      damping *= 10.0;
    }
  }
  const Eigen::Vector3d p_a = AnchorPoint(abr, nullptr);
  if (!(abr.z() > 0.0) || p_a.z() > options.max_depth_m || max_error > options.max_error_px) return std::nullopt;
  for (const Pose& T : T_c_a) {
    if ((T * p_a).z() < options.min_depth_m) return std::nullopt;
  }
  return views.front().T_w_c * p_a;
}

}  // namespace vio::msckf
