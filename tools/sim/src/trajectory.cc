#include "vio/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "vio/core/so3.h"
#include "vio/core/time.h"

namespace vio::sim {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

bool Positive(double x) { return std::isfinite(x) && x > 0.0; }
bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

/// Z-Y-X Euler angles (roll phi about x, pitch theta about y, yaw psi about z) and their rates.
struct EulerZyx {
  Eigen::Vector3d angles = Eigen::Vector3d::Zero();  ///< (roll, pitch, yaw), rad
  Eigen::Vector3d rates = Eigen::Vector3d::Zero();   ///< rad/s
};

Eigen::Matrix3d RotX(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d RotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d RotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

/// R_w_b = Rz(yaw) Ry(pitch) Rx(roll); body rate of R_w_b from the Euler rates.
void EulerToRotation(const EulerZyx& e, Eigen::Matrix3d* R_w_b, Eigen::Vector3d* omega_b) {
  const Eigen::Matrix3d Rx = RotX(e.angles.x());
  const Eigen::Matrix3d Ry = RotY(e.angles.y());
  *R_w_b = RotZ(e.angles.z()) * Ry * Rx;
  *omega_b = Rx.transpose() *
                 (Ry.transpose() * Eigen::Vector3d(0.0, 0.0, e.rates.z()) + Eigen::Vector3d(0.0, e.rates.y(), 0.0)) +
             Eigen::Vector3d(e.rates.x(), 0.0, 0.0);
}

/// a sin(2 pi t / period + phase) and its first two derivatives.
struct Sinusoid {
  double value, rate, accel;
};
Sinusoid EvalSinusoid(double amplitude, double period, double phase, double t) {
  const double w = kTwoPi / period;
  const double s = std::sin(w * t + phase);
  const double c = std::cos(w * t + phase);
  return {amplitude * s, amplitude * w * c, -amplitude * w * w * s};
}

class CircleTrajectory final : public Trajectory {
 public:
  explicit CircleTrajectory(const CircleTrajectoryOptions& o) : Trajectory(0.0, o.duration_s), o_(o) {}

  TrajectoryState Evaluate(double t_in) const override {
    const double t = std::clamp(t_in, t_begin(), t_end());
    const double w = kTwoPi * o_.laps / o_.duration_s;
    const double th = w * t;
    const double r = o_.radius_m;
    const double A = o_.vertical_amplitude_m;
    const double k = o_.vertical_cycles;
    TrajectoryState s;
    const Eigen::Vector3d p = o_.center_w + Eigen::Vector3d(r * std::cos(th), r * std::sin(th), A * std::sin(k * th));
    s.v_w_b = Eigen::Vector3d(-r * w * std::sin(th), r * w * std::cos(th), A * k * w * std::cos(k * th));
    s.a_w_b =
        Eigen::Vector3d(-r * w * w * std::cos(th), -r * w * w * std::sin(th), -A * k * k * w * w * std::sin(k * th));
    const Sinusoid roll = EvalSinusoid(o_.roll_amplitude_rad, o_.roll_period_s, 0.0, t);
    const Sinusoid pitch = EvalSinusoid(o_.pitch_amplitude_rad, o_.pitch_period_s, 0.0, t);
    EulerZyx e;
    e.angles = Eigen::Vector3d(roll.value, pitch.value, th + 0.5 * M_PI);
    e.rates = Eigen::Vector3d(roll.rate, pitch.rate, w);
    Eigen::Matrix3d R;
    EulerToRotation(e, &R, &s.omega_b);
    s.T_w_b = Pose(R, p);
    return s;
  }

 private:
  CircleTrajectoryOptions o_;
};

class RichRotationTrajectory final : public Trajectory {
 public:
  explicit RichRotationTrajectory(const RichRotationTrajectoryOptions& o) : Trajectory(0.0, o.duration_s), o_(o) {}

  TrajectoryState Evaluate(double t_in) const override {
    const double t = std::clamp(t_in, t_begin(), t_end());
    TrajectoryState s;
    Eigen::Vector3d p;
    EulerZyx e;
    for (int i = 0; i < 3; ++i) {
      const Sinusoid x = EvalSinusoid(o_.amplitude_m[i], o_.period_s[i], o_.phase_rad[i], t);
      p[i] = o_.center_w[i] + x.value;
      s.v_w_b[i] = x.rate;
      s.a_w_b[i] = x.accel;
      const Sinusoid a = EvalSinusoid(o_.angle_amplitude_rad[i], o_.angle_period_s[i], o_.angle_phase_rad[i], t);
      e.angles[i] = a.value;
      e.rates[i] = a.rate;
    }
    Eigen::Matrix3d R;
    EulerToRotation(e, &R, &s.omega_b);
    s.T_w_b = Pose(R, p);
    return s;
  }

 private:
  RichRotationTrajectoryOptions o_;
};

/// Uniform cubic B-spline basis at u in [0, 1): values, and derivatives w.r.t. u.
struct CubicBasis {
  Eigen::Vector4d b, db, ddb;
};

/// Ordinary basis (for R3): weights of control points i..i+3.
CubicBasis UniformBasis(double u) {
  const double u2 = u * u, u3 = u2 * u;
  CubicBasis c;
  c.b << (1 - u) * (1 - u) * (1 - u) / 6.0, (3 * u3 - 6 * u2 + 4) / 6.0, (-3 * u3 + 3 * u2 + 3 * u + 1) / 6.0, u3 / 6.0;
  c.db << -(1 - u) * (1 - u) / 2.0, (3 * u2 - 4 * u) / 2.0, (-3 * u2 + 2 * u + 1) / 2.0, u2 / 2.0;
  c.ddb << 1 - u, 3 * u - 2, -3 * u + 1, u;
  return c;
}

/// Cumulative basis (for SO(3)): b(0) = 1, b(j) = sum of the ordinary weights j..3.
CubicBasis CumulativeBasis(double u) {
  const CubicBasis o = UniformBasis(u);
  CubicBasis c = o;
  for (int j = 2; j >= 0; --j) {
    c.b[j] += c.b[j + 1];
    c.db[j] += c.db[j + 1];
    c.ddb[j] += c.ddb[j + 1];
  }
  return c;
}

/// Cumulative cubic B-spline on SO(3) x R3 with control point k at time (k - 1) h:
///   p(t) = sum_j B_j(u) P_{i+j},   R(t) = R_i prod_{j=1..3} Exp(Bc_j(u) d_{i+j}),
///   d_k = Log(R_{k-1}^T R_k),  t = (i + u) h.
class SplineTrajectory final : public Trajectory {
 public:
  SplineTrajectory(double h, double t_end, std::vector<Eigen::Vector3d> positions,
                   std::vector<Eigen::Quaterniond> rotations)
      : Trajectory(0.0, t_end), h_(h), positions_(std::move(positions)), rotations_(std::move(rotations)) {
    deltas_.resize(rotations_.size(), Eigen::Vector3d::Zero());
    for (size_t k = 1; k < rotations_.size(); ++k) {
      deltas_[k] = so3::Log(rotations_[k - 1].conjugate() * rotations_[k]);
    }
  }

  TrajectoryState Evaluate(double t_in) const override {
    const double t = std::clamp(t_in, t_begin(), t_end());
    const int last_segment = static_cast<int>(positions_.size()) - 4;
    const int i = std::clamp(static_cast<int>(std::floor(t / h_)), 0, last_segment);
    const double u = t / h_ - i;
    const CubicBasis ob = UniformBasis(u);
    TrajectoryState s;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int j = 0; j < 4; ++j) {
      p += ob.b[j] * positions_[i + j];
      s.v_w_b += (ob.db[j] / h_) * positions_[i + j];
      s.a_w_b += (ob.ddb[j] / (h_ * h_)) * positions_[i + j];
    }
    const CubicBasis cb = CumulativeBasis(u);
    Eigen::Quaterniond q = rotations_[i];
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();
    for (int j = 1; j < 4; ++j) {
      const Eigen::Vector3d& d = deltas_[i + j];
      const Eigen::Quaterniond A = so3::ExpQuaternion(cb.b[j] * d);
      q = q * A;
      // Body rate of R_{j-1} A_j: A_j^T omega_{j-1} plus A_j's own rate about its fixed axis.
      omega = A.conjugate() * omega + (cb.db[j] / h_) * d;
    }
    s.omega_b = omega;
    s.T_w_b = Pose(q, p);
    return s;
  }

 private:
  double h_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<Eigen::Quaterniond> rotations_;
  std::vector<Eigen::Vector3d> deltas_;
};

/// Average of the poses within +-half_window of time t (seconds, in `times`' clock); interpolated
/// between the neighbours when the window holds none.
Pose WindowAverage(const vio::io::Trajectory& poses, const std::vector<double>& times, double t, double half_window) {
  const auto lo = std::lower_bound(times.begin(), times.end(), t - half_window);
  const auto hi = std::upper_bound(times.begin(), times.end(), t + half_window);
  if (lo < hi) {
    const size_t begin = lo - times.begin(), end = hi - times.begin();
    const auto nearest = std::lower_bound(times.begin() + begin, times.begin() + end, t);
    size_t ref = std::min<size_t>(nearest - times.begin(), end - 1);
    if (ref > begin && std::abs(times[ref - 1] - t) < std::abs(times[ref] - t)) --ref;
    const Eigen::Quaterniond& q_ref = poses[ref].T_w_b.q();
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), phi = Eigen::Vector3d::Zero();
    for (size_t k = begin; k < end; ++k) {
      p += poses[k].T_w_b.p();
      phi += so3::Log(q_ref.conjugate() * poses[k].T_w_b.q());
    }
    const double n = static_cast<double>(end - begin);
    return Pose(q_ref * so3::ExpQuaternion(phi / n), p / n);
  }
  const size_t j = std::clamp<size_t>(lo - times.begin(), 1, times.size() - 1);
  const double alpha = std::clamp((t - times[j - 1]) / (times[j] - times[j - 1]), 0.0, 1.0);
  return se3::InterpolateSo3xR3(poses[j - 1].T_w_b, poses[j].T_w_b, alpha);
}

}  // namespace

ImuSample Trajectory::IdealImu(double t) const {
  const TrajectoryState s = Evaluate(t);
  ImuSample sample;
  sample.t = t;
  sample.gyro = s.omega_b;
  sample.accel = s.T_w_b.q().conjugate() * (s.a_w_b - GravityWorld());
  return sample;
}

Status CircleTrajectoryOptions::Validate() const {
  if (!Positive(radius_m)) return Status::Error("circle.radius_m: must be > 0");
  if (!Finite(center_w)) return Status::Error("circle.center_w: must be finite");
  if (!std::isfinite(vertical_amplitude_m)) return Status::Error("circle.vertical_amplitude_m: must be finite");
  if (!std::isfinite(vertical_cycles)) return Status::Error("circle.vertical_cycles: must be finite");
  if (!Positive(laps)) return Status::Error("circle.laps: must be > 0");
  if (!Positive(duration_s)) return Status::Error("circle.duration_s: must be > 0");
  if (!std::isfinite(roll_amplitude_rad) || !std::isfinite(pitch_amplitude_rad)) {
    return Status::Error("circle.roll/pitch_amplitude_rad: must be finite");
  }
  if (!Positive(roll_period_s) || !Positive(pitch_period_s)) {
    return Status::Error("circle.roll/pitch_period_s: must be > 0");
  }
  return Status::Ok();
}

Status RichRotationTrajectoryOptions::Validate() const {
  if (!Finite(center_w) || !Finite(amplitude_m) || !Finite(phase_rad) || !Finite(angle_amplitude_rad) ||
      !Finite(angle_phase_rad)) {
    return Status::Error("rich_rotation: centre, amplitudes and phases must be finite");
  }
  for (int i = 0; i < 3; ++i) {
    if (!Positive(period_s[i]) || !Positive(angle_period_s[i])) {
      return Status::Error("rich_rotation: periods must be > 0");
    }
  }
  if (std::abs(angle_amplitude_rad.y()) >= 0.5 * M_PI) {
    return Status::Error("rich_rotation.angle_amplitude_rad: pitch amplitude must stay below pi/2");
  }
  if (!Positive(duration_s)) return Status::Error("rich_rotation.duration_s: must be > 0");
  return Status::Ok();
}

Status SplineFitOptions::Validate() const {
  if (!Positive(knot_spacing_s)) return Status::Error("spline.knot_spacing_s: must be > 0");
  if (!std::isfinite(start_s) || start_s < 0.0) return Status::Error("spline.start_s: must be >= 0");
  if (!std::isfinite(duration_s) || duration_s < 0.0) return Status::Error("spline.duration_s: must be >= 0");
  return Status::Ok();
}

StatusOr<std::unique_ptr<Trajectory>> MakeCircleTrajectory(const CircleTrajectoryOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  return std::unique_ptr<Trajectory>(new CircleTrajectory(options));
}

StatusOr<std::unique_ptr<Trajectory>> MakeRichRotationTrajectory(const RichRotationTrajectoryOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  return std::unique_ptr<Trajectory>(new RichRotationTrajectory(options));
}

StatusOr<std::unique_ptr<Trajectory>> FitSplineTrajectory(const vio::io::Trajectory& poses,
                                                          const SplineFitOptions& options, TimestampNs* origin_ns) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (poses.size() < 2) return Status::Error("spline fit: needs at least 2 poses");
  const double h = options.knot_spacing_s;
  // The first control point sits at t = -h: t = 0 must be at least h after the first pose.
  const TimestampNs origin = poses.front().t_ns + SecondsToNs(std::max(options.start_s, h));
  std::vector<double> times(poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    times[k] = NsToSeconds(poses[k].t_ns - origin);
    if (k > 0 && !(times[k] > times[k - 1])) {
      return Status::Error("spline fit: pose stamps must strictly increase (pose " + std::to_string(k) + ")");
    }
  }
  // The last control point sits at t_end + 2h.
  const double available = times.back() - 2.0 * h;
  const double t_end = options.duration_s > 0.0 ? std::min(options.duration_s, available) : available;
  if (!(t_end >= h)) {
    return Status::Error("spline fit: the poses span too little time after start_s for knot spacing " +
                         std::to_string(h) + " s");
  }
  const int num_segments = static_cast<int>(std::ceil(t_end / h - 1e-9));
  const int num_points = num_segments + 3;
  std::vector<Eigen::Vector3d> positions(num_points);
  std::vector<Eigen::Quaterniond> rotations(num_points);
  for (int k = 0; k < num_points; ++k) {
    const Pose T = WindowAverage(poses, times, (k - 1) * h, 0.5 * h);
    positions[k] = T.p();
    rotations[k] = T.q();
  }
  if (origin_ns != nullptr) *origin_ns = origin;
  return std::unique_ptr<Trajectory>(new SplineTrajectory(h, t_end, std::move(positions), std::move(rotations)));
}

StatusOr<std::unique_ptr<Trajectory>> LoadSplineTrajectory(const std::string& path, const SplineFitOptions& options,
                                                           TimestampNs* origin_ns) {
  StatusOr<vio::io::Trajectory> poses = vio::io::ReadTrajectory(path);
  if (!poses.ok()) return poses.status();
  StatusOr<std::unique_ptr<Trajectory>> fit = FitSplineTrajectory(*poses, options, origin_ns);
  if (!fit.ok()) return Status::Error(path + ": " + fit.status().message());
  return fit;
}

Eigen::AlignedBox3d PositionBounds(const Trajectory& trajectory, double step_s) {
  Eigen::AlignedBox3d box;
  const int n = std::max(1, static_cast<int>(std::ceil(trajectory.duration() / step_s)));
  for (int k = 0; k <= n; ++k) {
    box.extend(trajectory.T_w_b(trajectory.t_begin() + trajectory.duration() * k / n).p());
  }
  return box;
}

}  // namespace vio::sim
