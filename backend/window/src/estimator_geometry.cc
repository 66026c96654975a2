#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "estimator_types.h"
#include "vio/core/so3.h"

namespace vio::estimator_internal {

NavState FrameState::nav_state() const {
  NavState s;
  s.q_w_b = Eigen::Quaterniond(PoseBlockRotation(pose.data())).normalized();
  s.p_w_b = PoseBlockPosition(pose.data());
  s.v_w_b = v_w_b();
  return s;
}

bool Landmark::ObservedIn(const FrameState* frame) const {
  return std::any_of(observations.begin(), observations.end(),
                     [frame](const Observation& o) { return o.frame == frame; });
}

bool Landmark::Erase(const FrameState* frame) {
  const auto it = std::find_if(observations.begin(), observations.end(),
                               [frame](const Observation& o) { return o.frame == frame; });
  if (it == observations.end()) return false;
  observations.erase(it);
  return true;
}

Ray ObservationRay(const Observation& obs, const Pose& T_b_c, double td, ReprojectionModel model) {
  const FrameState& f = *obs.frame;
  const double shift = td - f.td_ref;
  const Pose T_w_b = f.T_w_b();
  Ray ray;
  if (model == ReprojectionModel::kImuInterpolation) {
    // The body at the exposure, moved at the state's rates (ReprojectionFactorImuInterp).
    const Eigen::Vector3d omega_b = f.gyro - f.bg();
    const Eigen::Vector3d v_b = T_w_b.q().conjugate() * f.v_w_b();
    const Pose T_w_b_exposure(T_w_b.q() * so3::ExpQuaternion(omega_b * shift), T_w_b.p() + T_w_b.q() * (v_b * shift));
    ray.T_w_c = T_w_b_exposure * T_b_c;
    ray.bearing = obs.uv.homogeneous();
  } else {
    // The observation moved to the state instant (ReprojectionFactorFeatureVelocity).
    ray.T_w_c = T_w_b * T_b_c;
    ray.bearing = (obs.uv - shift * obs.velocity).homogeneous();
  }
  return ray;
}

Eigen::Vector3d LandmarkPointW(const Landmark& landmark, const Pose& T_b_c, double td, ReprojectionModel model) {
  const Ray host = ObservationRay(landmark.observations.front(), T_b_c, td, model);
  return host.T_w_c * (host.bearing / landmark.inverse_depth);
}

std::optional<double> TriangulateHostDepth(const Landmark& landmark, const Pose& T_b_c, double td,
                                           ReprojectionModel model, const TriangulationLimits& limits) {
  const int n = static_cast<int>(landmark.observations.size());
  if (n < 2) return std::nullopt;
  const Ray host = ObservationRay(landmark.observations.front(), T_b_c, td, model);
  const Eigen::Vector3d host_dir_w = host.T_w_c.q() * host.bearing.normalized();
  // Normal equations of the DLT rows [x P3 - P1; y P3 - P2] per view, in host coordinates.
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  double max_angle = 0.0;
  std::vector<Pose> T_c_ch(n);
  for (int i = 0; i < n; ++i) {
    const Ray ray = i == 0 ? host : ObservationRay(landmark.observations[i], T_b_c, td, model);
    T_c_ch[i] = ray.T_w_c.Inverse() * host.T_w_c;
    Eigen::Matrix<double, 3, 4> P;
    P << T_c_ch[i].R(), T_c_ch[i].p();
    Eigen::Matrix<double, 2, 4> rows;
    rows.row(0) = ray.bearing.x() * P.row(2) - P.row(0);
    rows.row(1) = ray.bearing.y() * P.row(2) - P.row(1);
    A += rows.transpose() * rows;
    const Eigen::Vector3d dir_w = ray.T_w_c.q() * ray.bearing.normalized();
    max_angle = std::max(max_angle, std::atan2(host_dir_w.cross(dir_w).norm(), host_dir_w.dot(dir_w)));
  }
  if (max_angle < limits.min_angle_rad) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(A);
  const Eigen::Vector4d X = solver.eigenvectors().col(0);
  if (!(std::abs(X.w()) > 1e-12)) return std::nullopt;
  const Eigen::Vector3d p_ch = X.head<3>() / X.w();
  const double depth = p_ch.z();
  if (!(depth >= limits.min_depth_m && depth <= limits.max_depth_m)) return std::nullopt;
  for (int i = 1; i < n; ++i) {
    if ((T_c_ch[i] * p_ch).z() < limits.min_depth_m) return std::nullopt;
  }
  return depth;
}

Parallax FrameParallax(const LandmarkMap& landmarks, const FrameState* a, const FrameState* b) {
  Parallax parallax;
  double sum = 0.0;
  for (const auto& [id, landmark] : landmarks) {
    const Observation* in_a = nullptr;
    const Observation* in_b = nullptr;
    for (const Observation& o : landmark.observations) {
      if (o.frame == a) in_a = &o;
      if (o.frame == b) in_b = &o;
    }
    if (in_a == nullptr || in_b == nullptr) continue;
    sum += (in_a->uv - in_b->uv).norm();
    ++parallax.common;
  }
  if (parallax.common > 0) parallax.mean = sum / parallax.common;
  return parallax;
}

}  // namespace vio::estimator_internal
