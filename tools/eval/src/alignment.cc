#include "vio/eval/alignment.h"

#include <cmath>

#include <Eigen/SVD>

namespace vio::eval {
namespace {

/// Singular values below this fraction of the largest count as zero (positions in metres).
constexpr double kRankTolerance = 1e-10;

struct CenteredPositions {
  Eigen::Matrix3Xd gt;   ///< Ground-truth positions minus their mean.
  Eigen::Matrix3Xd est;  ///< Estimated positions minus their mean.
  Eigen::Vector3d mean_gt;
  Eigen::Vector3d mean_est;
};

CenteredPositions Center(const MatchedTrajectories& matched) {
  const Eigen::Index n = static_cast<Eigen::Index>(matched.groundtruth.size());
  CenteredPositions c;
  c.gt.resize(3, n);
  c.est.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    c.gt.col(i) = matched.groundtruth[static_cast<size_t>(i)].T_w_b.p();
    c.est.col(i) = matched.estimate[static_cast<size_t>(i)].T_w_b.p();
  }
  c.mean_gt = c.gt.rowwise().mean();
  c.mean_est = c.est.rowwise().mean();
  c.gt.colwise() -= c.mean_gt;
  c.est.colwise() -= c.mean_est;
  return c;
}

/// Umeyama (1991): R = U S V^T from the SVD of the cross-covariance, S fixing det(R) = +1;
/// scale = trace(D S) / variance of the estimate.
StatusOr<Similarity> AlignUmeyama(const MatchedTrajectories& matched, bool with_scale) {
  if (matched.groundtruth.size() < 3) {
    return Status::Error("alignment: " + std::to_string(matched.groundtruth.size()) +
                         " pose pairs; se3/sim3 alignment needs at least 3");
  }
  const CenteredPositions c = Center(matched);
  const double n = static_cast<double>(c.gt.cols());
  const Eigen::Matrix3d covariance = c.gt * c.est.transpose() / n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& d = svd.singularValues();
  if (!(d(0) > 0.0) || d(1) <= kRankTolerance * d(0)) {
    return Status::Error(
        "alignment: estimated positions are (nearly) collinear or identical; "
        "the rotation is not observable");
  }
  Eigen::Vector3d s(1.0, 1.0, 1.0);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2) = -1.0;
  const Eigen::Matrix3d R_g_e = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  Similarity result;
  if (with_scale) {
    const double variance_est = c.est.squaredNorm() / n;
    result.scale = d.dot(s) / variance_est;
  }
  result.T_g_e = Pose(R_g_e, c.mean_gt - result.scale * R_g_e * c.mean_est);
  return result;
}

/// Yaw maximizing sum g_i . Rz(yaw) e_i over centered positions: atan2 of the summed 2-D cross
/// and dot products (z does not depend on yaw).
StatusOr<Similarity> AlignPosYaw(const MatchedTrajectories& matched) {
  if (matched.groundtruth.size() < 2) {
    return Status::Error("alignment: posyaw alignment needs at least 2 pose pairs");
  }
  const CenteredPositions c = Center(matched);
  const double dot = (c.gt.row(0).cwiseProduct(c.est.row(0)) + c.gt.row(1).cwiseProduct(c.est.row(1))).sum();
  const double cross = (c.gt.row(1).cwiseProduct(c.est.row(0)) - c.gt.row(0).cwiseProduct(c.est.row(1))).sum();
  const double spread = c.gt.topRows<2>().norm() * c.est.topRows<2>().norm();
  if (!(spread > 0.0) || std::hypot(dot, cross) <= kRankTolerance * spread) {
    return Status::Error("alignment: no horizontal motion; the yaw is not observable");
  }
  const double yaw = std::atan2(cross, dot);
  const Eigen::Matrix3d R_g_e = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Similarity result;
  result.T_g_e = Pose(R_g_e, c.mean_gt - R_g_e * c.mean_est);
  return result;
}

}  // namespace

std::string AlignmentModeName(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kNone: return "none";
    case AlignmentMode::kSe3: return "se3";
    case AlignmentMode::kSim3: return "sim3";
    case AlignmentMode::kPosYaw: return "posyaw";
  }
  return "unknown";
}

StatusOr<AlignmentMode> ParseAlignmentMode(const std::string& name) {
  for (const AlignmentMode mode :
       {AlignmentMode::kNone, AlignmentMode::kSe3, AlignmentMode::kSim3, AlignmentMode::kPosYaw}) {
    if (name == AlignmentModeName(mode)) return mode;
  }
  return Status::Error("alignment: unknown mode '" + name + "' (expected none, se3, sim3 or posyaw)");
}

io::StampedPose Similarity::Apply(const io::StampedPose& pose_in_e) const {
  const Pose& T_e_b = pose_in_e.T_w_b;
  return {pose_in_e.t_ns, Pose(T_g_e.q() * T_e_b.q(), scale * (T_g_e.q() * T_e_b.p()) + T_g_e.p())};
}

io::Trajectory Similarity::Apply(const io::Trajectory& trajectory_in_e) const {
  io::Trajectory result;
  result.reserve(trajectory_in_e.size());
  for (const io::StampedPose& pose : trajectory_in_e) result.push_back(Apply(pose));
  return result;
}

StatusOr<Similarity> AlignTrajectories(const MatchedTrajectories& matched, AlignmentMode mode) {
  CHECK_EQ(matched.groundtruth.size(), matched.estimate.size());
  switch (mode) {
    case AlignmentMode::kNone: return Similarity();
    case AlignmentMode::kSe3: return AlignUmeyama(matched, /*with_scale=*/false);
    case AlignmentMode::kSim3: return AlignUmeyama(matched, /*with_scale=*/true);
    case AlignmentMode::kPosYaw: return AlignPosYaw(matched);
  }
  return Status::Error("alignment: unknown mode");
}

}  // namespace vio::eval
