#pragma once
// Private to the initializer: the reprojection residual shared by the vision-only bundle adjustment
// (sfm.cc) and the joint visual-gyroscope bundle adjustment (gyro_alignment.cc).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vio::internal {

/// Parameter blocks: q_c_c0 [4] (Eigen x, y, z, w), t [3] with p_c = R_c_c0 p_c0 + t, point p_c0 [3].
/// Residual: (projection - observation) on the normalized image plane divided by `sigma`.
class ReprojectionError {
 public:
  ReprojectionError(const Eigen::Vector2d& xy, double sigma) : xy_(xy), inv_sigma_(1.0 / sigma) {}

  template <typename T>
  bool operator()(const T* q, const T* t, const T* p, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(t);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> point(p);
    const Eigen::Matrix<T, 3, 1> pc = rotation * point + translation;
    residual[0] = (pc.x() / pc.z() - static_cast<T>(xy_.x())) * static_cast<T>(inv_sigma_);
    residual[1] = (pc.y() / pc.z() - static_cast<T>(xy_.y())) * static_cast<T>(inv_sigma_);
    return true;
  }

 private:
  Eigen::Vector2d xy_;
  double inv_sigma_;
};

}  // namespace vio::internal
