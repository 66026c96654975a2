#include "vio/sim/groundtruth_fusion.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "vio/core/imu.h"
#include "vio/core/so3.h"

namespace vio::sim {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

Eigen::Vector3d BiasCorrectedGyro(const RecordedImu& imu, size_t k) {
  Eigen::Vector3d bg, ba;
  imu.BiasesAt(imu.records[k].t_ns, &bg, &ba);
  return imu.records[k].gyro - bg;
}

/// Linear between the samples around t_ns (IMU clock); the first or last sample outside them.
Eigen::Vector3d BiasCorrectedGyroAt(const RecordedImu& imu, TimestampNs t_ns) {
  const std::vector<io::ImuRecord>& r = imu.records;
  const auto after =
      std::lower_bound(r.begin(), r.end(), t_ns, [](const io::ImuRecord& s, TimestampNs t) { return s.t_ns < t; });
  const size_t k = static_cast<size_t>(after - r.begin());
  if (k == 0) return BiasCorrectedGyro(imu, 0);
  if (k == r.size()) return BiasCorrectedGyro(imu, r.size() - 1);
  const double alpha = static_cast<double>(t_ns - r[k - 1].t_ns) / static_cast<double>(r[k].t_ns - r[k - 1].t_ns);
  return (1.0 - alpha) * BiasCorrectedGyro(imu, k - 1) + alpha * BiasCorrectedGyro(imu, k);
}

/// Samples [first, end) of the IMU: the rotation at each, integrated from the groundtruth pose
/// before it and corrected towards the one after. `gt_ns`: the groundtruth stamps on the IMU clock.
std::vector<Eigen::Quaterniond> FuseRotations(const io::Trajectory& groundtruth, const std::vector<TimestampNs>& gt_ns,
                                              const RecordedImu& imu, size_t first, size_t end) {
  std::vector<Eigen::Quaterniond> rotations;
  rotations.reserve(end - first);
  size_t i = first;
  for (size_t k = 0; k + 1 < groundtruth.size() && i < end; ++k) {
    const TimestampNs a = gt_ns[k], b = gt_ns[k + 1];
    const bool last = k + 2 == groundtruth.size();
    Eigen::Quaterniond q = groundtruth[k].T_w_b.q();
    TimestampNs t = a;
    Eigen::Vector3d rate = BiasCorrectedGyroAt(imu, a);
    std::vector<Eigen::Quaterniond> forward;
    std::vector<TimestampNs> stamps;
    for (; i < end && (imu.records[i].t_ns < b || (last && imu.records[i].t_ns <= b)); ++i) {
      const Eigen::Vector3d next = BiasCorrectedGyro(imu, i);
      q = q * so3::ExpQuaternion(0.5 * (rate + next) * NsToSeconds(imu.records[i].t_ns - t));
      forward.push_back(q);
      stamps.push_back(imu.records[i].t_ns);
      t = imu.records[i].t_ns;
      rate = next;
    }
    const Eigen::Quaterniond q_end =
        q * so3::ExpQuaternion(0.5 * (rate + BiasCorrectedGyroAt(imu, b)) * NsToSeconds(b - t));
    const Eigen::Vector3d mismatch = so3::Log(q_end.conjugate() * groundtruth[k + 1].T_w_b.q());
    for (size_t j = 0; j < forward.size(); ++j) {
      const double alpha = static_cast<double>(stamps[j] - a) / static_cast<double>(b - a);
      rotations.push_back((forward[j] * so3::ExpQuaternion(alpha * mismatch)).normalized());
    }
  }
  return rotations;
}

/// Adds w^2 (row^T row) to the normal matrix and w^2 row^T target to the right-hand side.
void AddRow(const std::vector<int>& columns, const std::vector<double>& row, const Eigen::Vector3d& target, double w,
            Triplets* normal, Eigen::MatrixX3d* rhs) {
  for (size_t a = 0; a < columns.size(); ++a) {
    for (size_t b = 0; b < columns.size(); ++b) normal->emplace_back(columns[a], columns[b], w * w * row[a] * row[b]);
    rhs->row(columns[a]) += w * w * row[a] * target.transpose();
  }
}

}  // namespace

Status GroundtruthFusionOptions::Validate() const {
  if (!PositiveFinite(position_sigma_m)) return Status::Error("groundtruth fusion: position_sigma_m must be > 0");
  if (!PositiveFinite(accel_sigma)) return Status::Error("groundtruth fusion: accel_sigma must be > 0");
  return Status::Ok();
}

StatusOr<io::Trajectory> FuseGroundtruthWithImu(const io::Trajectory& groundtruth, const RecordedImu& imu,
                                                double delay_s, const GroundtruthFusionOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (groundtruth.size() < 2) return Status::Error("groundtruth fusion: fewer than 2 groundtruth poses");
  const TimestampNs delay_ns = SecondsToNs(delay_s);
  std::vector<TimestampNs> gt_ns;
  for (const io::StampedPose& p : groundtruth) gt_ns.push_back(p.t_ns - delay_ns);
  const std::vector<io::ImuRecord>& r = imu.records;
  size_t first = 0;
  while (first < r.size() && r[first].t_ns < gt_ns.front()) ++first;
  size_t end = first;
  while (end < r.size() && r[end].t_ns <= gt_ns.back()) ++end;
  const int n = static_cast<int>(end - first);
  if (n < 3) return Status::Error("groundtruth fusion: fewer than 3 IMU samples within the groundtruth's span");

  const std::vector<Eigen::Quaterniond> rotations = FuseRotations(groundtruth, gt_ns, imu, first, end);
  Triplets normal;
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(n, 3);
  const double accel_weight = 1.0 / options.accel_sigma;
  for (int i = 1; i + 1 < n; ++i) {
    const double h1 = NsToSeconds(r[first + i].t_ns - r[first + i - 1].t_ns);
    const double h2 = NsToSeconds(r[first + i + 1].t_ns - r[first + i].t_ns);
    const double c = 2.0 / (h1 + h2);
    Eigen::Vector3d bg, ba;
    imu.BiasesAt(r[first + i].t_ns, &bg, &ba);
    const Eigen::Vector3d a_w = rotations[i] * (r[first + i].accel - ba) + GravityWorld();
    AddRow({i - 1, i, i + 1}, {c / h1, -c * (1.0 / h1 + 1.0 / h2), c / h2}, a_w, accel_weight, &normal, &rhs);
  }
  const double position_weight = 1.0 / options.position_sigma_m;
  // Poses outside the samples' span (by less than a sample at the start, by the rest of the
  // groundtruth where the IMU ends first) constrain nothing.
  int j = 0;
  for (size_t k = 0; k < groundtruth.size() && gt_ns[k] <= r[first + n - 1].t_ns; ++k) {
    if (gt_ns[k] < r[first].t_ns) continue;
    while (j + 1 < n && r[first + j + 1].t_ns <= gt_ns[k]) ++j;
    const Eigen::Vector3d& p = groundtruth[k].T_w_b.p();
    if (j + 1 == n) {
      AddRow({j}, {1.0}, p, position_weight, &normal, &rhs);
      continue;
    }
    const double f = static_cast<double>(gt_ns[k] - r[first + j].t_ns) /
                     static_cast<double>(r[first + j + 1].t_ns - r[first + j].t_ns);
    AddRow({j, j + 1}, {1.0 - f, f}, p, position_weight, &normal, &rhs);
  }
  Eigen::SparseMatrix<double> H(n, n);
  H.setFromTriplets(normal.begin(), normal.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
  if (ldlt.info() != Eigen::Success) return Status::Error("groundtruth fusion: the position system is singular");
  const Eigen::MatrixX3d positions = ldlt.solve(rhs);

  io::Trajectory fused(n);
  for (int i = 0; i < n; ++i) {
    fused[i].t_ns = r[first + i].t_ns + delay_ns;
    fused[i].T_w_b = Pose(rotations[i], positions.row(i).transpose());
  }
  return fused;
}

}  // namespace vio::sim
