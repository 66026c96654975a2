// The factors agree with the simulator's ground truth: conventions (gravity, frames, the sign of
// td, the state instants) match across modules, not only the factors with themselves.

#include <cmath>
#include <map>
#include <memory>

#include <gtest/gtest.h>

#include "vio/backend/imu_factor.h"
#include "vio/backend/parameter_blocks.h"
#include "vio/backend/reprojection_factor_feature_velocity.h"
#include "vio/backend/reprojection_factor_imu_interp.h"
#include "vio/sim/simulator.h"

namespace vio {
namespace {

constexpr double kTrueTd = 0.03;  // s: images exposed 30 ms after their stamps (IMU clock)

sim::SimulatedSequence NoiseFreeSequence() {
  sim::Scenario scenario = sim::HuangCircleScenario(kTrueTd, /*seed=*/4);
  scenario.imu.add_noise = false;
  scenario.imu.add_bias_random_walk = false;
  scenario.trajectory.circle.duration_s = 8.0;
  scenario.trajectory.circle.laps = 0.4;
  StatusOr<sim::SimulatedSequence> sequence = sim::SimulateFeatures(scenario);
  CHECK(sequence.ok()) << sequence.status().message();
  return std::move(sequence).value();
}

class SimConsistencyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { sequence_ = new sim::SimulatedSequence(NoiseFreeSequence()); }
  static void TearDownTestSuite() { delete sequence_; }

  static PoseBlock PoseAt(double t) { return ToPoseBlock(sequence_->trajectory->T_w_b(t)); }

  static sim::SimulatedSequence* sequence_;
};

sim::SimulatedSequence* SimConsistencyTest::sequence_ = nullptr;

TEST_F(SimConsistencyTest, ImuFactorVanishesAtTheTrueStates) {
  const double t_i = 2.0, t_j = 2.1;
  StatusOr<ImuPreintegration> pre = ImuPreintegration::Create(
      sequence_->ImuSamples(), t_i, t_j, sequence_->truth.imu.noise, sequence_->bg0, sequence_->ba0);
  ASSERT_TRUE(pre.ok()) << pre.status().message();
  const ImuFactor factor(std::make_shared<const ImuPreintegration>(std::move(pre).value()));
  PoseBlock pose_i = PoseAt(t_i), pose_j = PoseAt(t_j);
  SpeedBiasBlock sb_i, sb_j;
  sb_i << sequence_->trajectory->Evaluate(t_i).v_w_b, sequence_->bg0, sequence_->ba0;
  sb_j << sequence_->trajectory->Evaluate(t_j).v_w_b, sequence_->bg0, sequence_->ba0;
  const double* parameters[] = {pose_i.data(), sb_i.data(), pose_j.data(), sb_j.data()};
  Eigen::Matrix<double, 15, 1> residual;
  ASSERT_TRUE(factor.Evaluate(parameters, residual.data(), nullptr));
  // Whitened: well below one sigma of the preintegration noise with noise-free samples.
  EXPECT_LT(residual.norm(), 0.3) << residual.transpose();
  // Gravity with the wrong sign would be far off.
  const ImuFactor flipped(std::make_shared<const ImuPreintegration>(factor.preintegration()), -GravityWorld());
  ASSERT_TRUE(flipped.Evaluate(parameters, residual.data(), nullptr));
  EXPECT_GT(residual.norm(), 100.0);
}

// Residuals of every landmark seen in two frames of camera 0, with the keyframe states at the
// image stamps (td_ref = 0): small at the true td, large at td = 0.
class ReprojectionAtTruth : public SimConsistencyTest {
 protected:
  struct Pair {
    Eigen::Vector2d uv_host, uv_target, velocity_host, velocity_target;
    double rho_exposure = 0.0;  ///< inverse depth in the host camera at its exposure
    double rho_state = 0.0;     ///< ... at the host state instant (the stamp, td_ref = 0)
  };

  void SetUp() override {
    frames_ = sequence_->CameraFrames(0);
    const CameraCalibration& cam = sequence_->truth.cameras[0];
    focal_ = cam.params[0];
    center_ = Eigen::Vector2d(cam.params[2], cam.params[3]);
    T_b_c_ = ToPoseBlock(cam.T_b_c);
    host_ = 60;
    target_ = 64;
    const auto uv_host = Normalized(host_), uv_target = Normalized(target_);
    const auto vel_host = Velocities(host_), vel_target = Velocities(target_);
    const Pose T_c_w_exposure = frames_[host_]->T_w_c.Inverse();
    const Pose T_c_w_state = (sequence_->trajectory->T_w_b(StampTime(host_)) * cam.T_b_c).Inverse();
    for (const auto& [id, uv] : uv_host) {
      if (!uv_target.count(id) || !vel_host.count(id) || !vel_target.count(id)) continue;
      Pair p;
      p.uv_host = uv;
      p.uv_target = uv_target.at(id);
      p.velocity_host = vel_host.at(id);
      p.velocity_target = vel_target.at(id);
      p.rho_exposure = 1.0 / (T_c_w_exposure * sequence_->landmarks[id].p_w).z();
      p.rho_state = 1.0 / (T_c_w_state * sequence_->landmarks[id].p_w).z();
      pairs_.push_back(p);
    }
    ASSERT_GT(pairs_.size(), 20u);
  }

  std::map<int64_t, Eigen::Vector2d> Normalized(int frame) const {
    std::map<int64_t, Eigen::Vector2d> out;
    for (const auto& o : frames_[frame]->obs) out[o.landmark_id] = (o.uv_ideal - center_) / focal_;
    return out;
  }

  // Central differences over the neighbouring frames (what a tracker measures).
  std::map<int64_t, Eigen::Vector2d> Velocities(int frame) const {
    const auto before = Normalized(frame - 1), after = Normalized(frame + 1);
    const double dt = NsToSeconds(frames_[frame + 1]->t_ns - frames_[frame - 1]->t_ns);
    std::map<int64_t, Eigen::Vector2d> out;
    for (const auto& [id, uv] : after) {
      if (before.count(id)) out[id] = (uv - before.at(id)) / dt;
    }
    return out;
  }

  double StampTime(int frame) const { return sequence_->ToSeconds(frames_[frame]->t_ns); }

  InterpolatedObservation InterpAt(int frame, const Eigen::Vector2d& uv) const {
    const sim::TrajectoryState s = sequence_->trajectory->Evaluate(StampTime(frame));
    InterpolatedObservation obs;
    obs.uv = uv;
    obs.angular_rate_b = s.omega_b;
    obs.velocity_b = s.T_w_b.q().conjugate() * s.v_w_b;
    obs.td_ref = 0.0;
    return obs;
  }

  // RMS residual in pixels (sqrt information = focal length: unit pixel sigma). The IMU model
  // anchors landmarks in the host camera at its exposure, the feature-velocity model at the state.
  template <typename MakeFactor>
  double RmsResidualPx(double td, bool anchor_at_exposure, MakeFactor make_factor) {
    PoseBlock host = PoseAt(StampTime(host_)), target = PoseAt(StampTime(target_));
    double sum = 0.0;
    for (Pair& p : pairs_) {
      const std::unique_ptr<ceres::CostFunction> factor = make_factor(p);
      const double* rho = anchor_at_exposure ? &p.rho_exposure : &p.rho_state;
      const double* parameters[] = {host.data(), target.data(), T_b_c_.data(), rho, &td};
      Eigen::Vector2d r;
      CHECK(factor->Evaluate(parameters, r.data(), nullptr));
      sum += r.squaredNorm();
    }
    return std::sqrt(sum / pairs_.size());
  }

  std::vector<const sim::FeatureFrame*> frames_;
  double focal_ = 0.0;
  Eigen::Vector2d center_;
  PoseBlock T_b_c_;
  int host_ = 0, target_ = 0;
  std::vector<Pair> pairs_;
};

TEST_F(ReprojectionAtTruth, ImuInterpolationModelExplainsTheTimeOffset) {
  auto make = [&](const Pair& p) -> std::unique_ptr<ceres::CostFunction> {
    return std::make_unique<ReprojectionFactorImuInterp>(InterpAt(host_, p.uv_host), InterpAt(target_, p.uv_target),
                                                         focal_);
  };
  const double at_truth = RmsResidualPx(kTrueTd, true, make);
  const double at_zero = RmsResidualPx(0.0, true, make);
  const double wrong_sign = RmsResidualPx(-kTrueTd, true, make);
  EXPECT_LT(at_truth, 0.2);
  EXPECT_GT(at_zero, 10.0 * at_truth);
  EXPECT_GT(wrong_sign, at_zero);
}

TEST_F(ReprojectionAtTruth, FeatureVelocityModelExplainsTheTimeOffset) {
  auto make = [&](const Pair& p) -> std::unique_ptr<ceres::CostFunction> {
    return std::make_unique<ReprojectionFactorFeatureVelocity>(VelocityObservation{p.uv_host, p.velocity_host, 0.0},
                                                               VelocityObservation{p.uv_target, p.velocity_target, 0.0},
                                                               focal_);
  };
  const double at_truth = RmsResidualPx(kTrueTd, false, make);
  const double at_zero = RmsResidualPx(0.0, false, make);
  const double wrong_sign = RmsResidualPx(-kTrueTd, false, make);
  EXPECT_LT(at_truth, 0.3);
  EXPECT_GT(at_zero, 5.0 * at_truth);
  EXPECT_GT(wrong_sign, at_zero);
}

}  // namespace
}  // namespace vio
