#pragma once
// A small, exactly consistent visual-inertial problem for the marginalization tests: keyframe
// states chained by IMU preintegration, landmarks anchored as inverse depths in their host
// keyframe and observed (with pixel noise) by the other keyframes.

#include <memory>
#include <random>
#include <vector>

#include <ceres/problem.h>

#include "factor_test_util.h"
#include "vio/backend/imu_factor.h"
#include "vio/backend/parameter_blocks.h"
#include "vio/backend/pose_manifold.h"
#include "vio/backend/reprojection_factor_imu_interp.h"
#include "vio/core/draw_vector.h"

namespace vio::test {

class SmallVioProblem {
 public:
  struct Observation {
    int keyframe = 0;
    Eigen::Vector2d uv;
  };
  struct Landmark {
    int host = 0;
    Eigen::Vector2d uv_host;
    double rho = 0.0;                       ///< the parameter block
    std::vector<Observation> observations;  ///< in keyframes other than the host
  };

  static constexpr double kSqrtInformation = 460.0 / 0.5;  // focal / pixel sigma

  SmallVioProblem(unsigned seed, int num_keyframes, int landmarks_per_keyframe, double keyframe_dt = 0.1) : rng_(seed) {
    const double t_end = keyframe_dt * (num_keyframes - 1);
    const std::vector<ImuSample> samples = RandomImuSamples(rng_, 0.0, t_end, 200.0);
    bg_ = RandomVector(rng_, 0.01);
    ba_ = RandomVector(rng_, 0.1);
    NavState state;
    state.q_w_b = so3::ExpQuaternion(RandomVector(rng_, 0.1));
    state.p_w_b = RandomVector(rng_, 1.0);
    state.v_w_b = RandomVector(rng_, 0.5);
    for (int k = 0; k < num_keyframes; ++k) {
      const double t = k * keyframe_dt;
      if (k > 0) {
        auto pre = ImuPreintegration::Create(samples, t - keyframe_dt, t, ImuNoise(), bg_, ba_);
        CHECK(pre.ok()) << pre.status().message();
        preintegrations_.push_back(std::make_shared<const ImuPreintegration>(std::move(pre).value()));
        state = preintegrations_.back()->Predict(state, bg_, ba_, GravityWorld());
      }
      poses_.push_back(ToPoseBlock(Pose(state.q_w_b, state.p_w_b)));
      speed_bias_.push_back(MakeSpeedBias(state.v_w_b, bg_, ba_));
      angular_rates_.emplace_back(GyroAt(samples, t) - bg_);
    }
    // Camera looking along body x.
    Eigen::Matrix3d R_b_c;
    R_b_c << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    extrinsic_ = ToPoseBlock(Pose(Eigen::Quaterniond(R_b_c) * so3::ExpQuaternion(RandomVector(rng_, 0.05)),
                                  Eigen::Vector3d(0.05, -0.02, 0.01)));
    MakeLandmarks(landmarks_per_keyframe);
  }

  int num_keyframes() const { return static_cast<int>(poses_.size()); }
  double* pose(int k) { return poses_[k].data(); }
  double* speed_bias(int k) { return speed_bias_[k].data(); }
  double* extrinsic() { return extrinsic_.data(); }
  double* td() { return &td_; }
  std::vector<Landmark>& landmarks() { return landmarks_; }
  const PoseManifold* pose_manifold() const { return &pose_manifold_; }

  /// Options for problems built by AddToProblem: the manifold is owned by this object.
  static ceres::Problem::Options ProblemOptions() {
    ceres::Problem::Options options;
    options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    return options;
  }

  /// Adds every block and factor (IMU between consecutive keyframes, one reprojection per
  /// observation, robustified by `reprojection_loss` when given; the problem must not own it).
  void AddToProblem(ceres::Problem* problem, ceres::LossFunction* reprojection_loss = nullptr) {
    for (int k = 0; k < num_keyframes(); ++k) {
      problem->AddParameterBlock(pose(k), kPoseBlockSize, &pose_manifold_);
      problem->AddParameterBlock(speed_bias(k), kSpeedBiasBlockSize);
    }
    problem->AddParameterBlock(extrinsic(), kPoseBlockSize, &pose_manifold_);
    problem->AddParameterBlock(td(), 1);
    for (int k = 1; k < num_keyframes(); ++k) {
      problem->AddResidualBlock(new ImuFactor(preintegrations_[k - 1]), nullptr, pose(k - 1), speed_bias(k - 1),
                                pose(k), speed_bias(k));
    }
    for (Landmark& l : landmarks_) {
      for (const Observation& o : l.observations) {
        problem->AddResidualBlock(
            new ReprojectionFactorImuInterp(InterpObservation(l.host, l.uv_host), InterpObservation(o.keyframe, o.uv),
                                            kSqrtInformation),
            reprojection_loss, pose(l.host), pose(o.keyframe), extrinsic(), &l.rho, td());
      }
    }
  }

  /// Gaussian noise on every estimated block (pose tangent, speed, biases, inverse depths).
  void Perturb(double position_sigma, double rotation_sigma, double speed_sigma, double rho_relative_sigma) {
    for (int k = 0; k < num_keyframes(); ++k) {
      Eigen::Matrix<double, 6, 1> delta;
      delta << RandomVector(rng_, position_sigma), RandomVector(rng_, rotation_sigma);
      PoseBlock perturbed;
      pose_manifold_.Plus(pose(k), delta.data(), perturbed.data());
      poses_[k] = perturbed;
      speed_bias_[k].head<3>() += RandomVector(rng_, speed_sigma);
    }
    std::normal_distribution<double> normal(0.0, rho_relative_sigma);
    for (Landmark& l : landmarks_) l.rho *= 1.0 + normal(rng_);
  }

 private:
  static Eigen::Vector3d GyroAt(const std::vector<ImuSample>& samples, double t) {
    size_t i = 1;
    while (samples[i].t < t) ++i;
    return InterpolateImu(samples[i - 1], samples[i], t).gyro;
  }

  InterpolatedObservation InterpObservation(int k, const Eigen::Vector2d& uv) const {
    InterpolatedObservation obs;
    obs.uv = uv;
    obs.angular_rate_b = angular_rates_[k];
    const Eigen::Quaterniond q_w_b(PoseBlockRotation(poses_[k].data()));
    obs.velocity_b = q_w_b.conjugate() * speed_bias_[k].head<3>();
    obs.td_ref = 0.0;
    return obs;
  }

  void MakeLandmarks(int per_keyframe) {
    std::uniform_real_distribution<double> uv_dist(-0.4, 0.4), depth_dist(2.0, 6.0);
    std::normal_distribution<double> pixel_noise(0.0, 1.0 / kSqrtInformation);
    const Pose T_b_c = FromPoseBlock(extrinsic_.data());
    for (int host = 0; host < num_keyframes(); ++host) {
      const Pose T_w_ch = FromPoseBlock(poses_[host].data()) * T_b_c;
      for (int n = 0; n < per_keyframe; ++n) {
        Landmark l;
        l.host = host;
        l.uv_host = vio::DrawVector<2>(uv_dist, rng_);
        const double depth = depth_dist(rng_);
        l.rho = 1.0 / depth;
        const Eigen::Vector3d p_w = T_w_ch * (Eigen::Vector3d(l.uv_host.homogeneous()) * depth);
        for (int k = 0; k < num_keyframes(); ++k) {
          if (k == host) continue;
          const Eigen::Vector3d p_c = (FromPoseBlock(poses_[k].data()) * T_b_c).Inverse() * p_w;
          if (p_c.z() < 0.5) continue;
          const Eigen::Vector2d uv = p_c.head<2>() / p_c.z();
          if (uv.cwiseAbs().maxCoeff() > 0.8) continue;
          l.observations.push_back({k, uv + vio::DrawVector<2>(pixel_noise, rng_)});
        }
        if (!l.observations.empty()) landmarks_.push_back(l);
      }
    }
  }

  std::mt19937 rng_;
  Eigen::Vector3d bg_, ba_;
  std::vector<std::shared_ptr<const ImuPreintegration>> preintegrations_;
  std::vector<PoseBlock> poses_;
  std::vector<SpeedBiasBlock> speed_bias_;
  std::vector<Eigen::Vector3d> angular_rates_;
  PoseBlock extrinsic_;
  double td_ = 0.0;
  std::vector<Landmark> landmarks_;
  PoseManifold pose_manifold_;
};

}  // namespace vio::test
