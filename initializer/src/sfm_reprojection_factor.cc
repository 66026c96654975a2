#include "vio/initializer/sfm_reprojection_factor.h"

#include <Eigen/Geometry>

#include "vio/core/so3.h"

namespace vio {

SfmReprojectionFactor::SfmReprojectionFactor(const Eigen::Vector2d& xy, double sigma)
    : xy_(xy), inv_sigma_(1.0 / sigma) {}

bool SfmReprojectionFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> v(parameters[0]);
  const double w = parameters[0][3];
  const Eigen::Map<const Eigen::Vector3d> t(parameters[1]);
  const Eigen::Map<const Eigen::Vector3d> p(parameters[2]);
  const Eigen::Vector3d v_x_p = v.cross(p);
  const Eigen::Vector3d p_c = p + 2.0 * w * v_x_p + 2.0 * v.cross(v_x_p) + t;
  const double inv_z = 1.0 / p_c.z();
  residuals[0] = (p_c.x() * inv_z - xy_.x()) * inv_sigma_;
  residuals[1] = (p_c.y() * inv_z - xy_.y()) * inv_sigma_;
  if (jacobians == nullptr) return true;

  Eigen::Matrix<double, 2, 3> d_r_d_pc;
  d_r_d_pc << inv_z, 0.0, -p_c.x() * inv_z * inv_z, 0.0, inv_z, -p_c.y() * inv_z * inv_z;
  d_r_d_pc *= inv_sigma_;
  if (jacobians[0] != nullptr) {
    Eigen::Matrix<double, 3, 4> d_pc_d_q;
    d_pc_d_q.leftCols<3>() = -2.0 * w * Hat(p) + 2.0 * (v.dot(p) * Eigen::Matrix3d::Identity() + v * p.transpose() -
                                                        2.0 * p * v.transpose());
    d_pc_d_q.col(3) = 2.0 * v_x_p;
    Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> d_r_d_q(jacobians[0]);
    d_r_d_q = d_r_d_pc * d_pc_d_q;
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> d_r_d_t(jacobians[1]);
    d_r_d_t = d_r_d_pc;
  }
  if (jacobians[2] != nullptr) {
    const Eigen::Matrix3d V = Hat(v);
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> d_r_d_p(jacobians[2]);
    d_r_d_p = d_r_d_pc * (Eigen::Matrix3d::Identity() + 2.0 * w * V + 2.0 * V * V);
  }
  return true;
}

}  // namespace vio
