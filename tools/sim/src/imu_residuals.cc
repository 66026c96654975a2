#include "vio/sim/imu_residuals.h"

#include <cmath>
#include <complex>
#include <string>

namespace vio::sim {
namespace {

using Series = std::vector<Eigen::Vector3d>;

SensorResidualStats Analyze(const Series& r, double rate_hz, const ImuResidualOptions& options) {
  SensorResidualStats s;
  const double n = static_cast<double>(r.size());
  for (const Eigen::Vector3d& x : r) s.mean += x / n;
  for (const Eigen::Vector3d& x : r) s.std += (x - s.mean).cwiseAbs2() / n;
  s.std = s.std.cwiseSqrt();

  // Open-loop integration over consecutive windows, mean residual removed (a constant bias error
  // is not what the noise model describes).
  const double dt = 1.0 / rate_hz;
  for (const double window_s : options.integration_windows_s) {
    const size_t m = static_cast<size_t>(std::lround(window_s * rate_hz));
    double sum = 0.0;
    int count = 0;
    for (size_t i = 0; m > 0 && i + m <= r.size(); i += m, ++count) {
      Eigen::Vector3d integral = Eigen::Vector3d::Zero();
      for (size_t k = i; k < i + m; ++k) integral += (r[k] - s.mean) * dt;
      sum += integral.squaredNorm();
    }
    s.integrated_rms.push_back(count > 0 ? std::sqrt(sum / count) : 0.0);
  }
  if (!s.integrated_rms.empty()) {
    s.equivalent_density = s.integrated_rms.back() / std::sqrt(3.0 * options.integration_windows_s.back());
  }

  // Welch: Hann-windowed segments, half overlap; one-sided periodogram scaled so that the bands add
  // up to the variance.
  const int L = options.segment_samples;
  std::vector<double> hann(L);
  double hann_power = 0.0;
  for (int k = 0; k < L; ++k) {
    hann[k] = 0.5 - 0.5 * std::cos(2.0 * M_PI * k / L);
    hann_power += hann[k] * hann[k];
  }
  std::vector<Eigen::Vector3d> power(L / 2 + 1, Eigen::Vector3d::Zero());
  int segments = 0;
  for (size_t start = 0; start + L <= r.size(); start += L / 2, ++segments) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int f = 0; f <= L / 2; ++f) {
        std::complex<double> acc = 0.0;
        for (int k = 0; k < L; ++k) {
          acc += hann[k] * (r[start + k][axis] - s.mean[axis]) * std::polar(1.0, -2.0 * M_PI * f * k / L);
        }
        const double one_sided = (f == 0 || f == L / 2) ? 1.0 : 2.0;
        power[f][axis] += one_sided * std::norm(acc) / (L * hann_power);
      }
    }
  }
  const std::vector<double>& edges = options.band_edges_hz;
  s.band_variance.assign(edges.size() > 1 ? edges.size() - 1 : 0, Eigen::Vector3d::Zero());
  for (int f = 0; f <= L / 2; ++f) {
    const double hz = f * rate_hz / L;
    for (size_t b = 0; b + 1 < edges.size(); ++b) {
      const bool last = b + 2 == edges.size();
      if (hz >= edges[b] && (hz < edges[b + 1] || (last && hz <= edges[b + 1]))) {
        s.band_variance[b] += power[f] / std::max(segments, 1);
      }
    }
  }
  return s;
}

}  // namespace

Eigen::Vector3d SensorBandStd(const SensorResidualStats& stats, const ImuResidualOptions& options) {
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();
  for (size_t b = 0; b < stats.band_variance.size(); ++b) {
    if (options.band_edges_hz[b] >= options.sensor_band_from_hz) variance += stats.band_variance[b];
  }
  return variance.cwiseSqrt();
}

StatusOr<ImuResidualStats> MeasureImuResiduals(const SimulatedSequence& sequence, const ImuResidualOptions& options) {
  const size_t n = sequence.imu.size();
  if (options.segment_samples < 8 || n < static_cast<size_t>(options.segment_samples)) {
    return Status::Error("imu residuals: " + std::to_string(n) + " samples, fewer than one spectrum segment");
  }
  if (sequence.groundtruth.size() != n) {
    return Status::Error("imu residuals: the groundtruth rows must be at the IMU samples (groundtruth_rate imu)");
  }
  Series gyro(n), accel(n);
  for (size_t k = 0; k < n; ++k) {
    if (sequence.groundtruth[k].t_ns != sequence.imu[k].t_ns) {
      return Status::Error("imu residuals: groundtruth row " + std::to_string(k) + " is not at IMU sample " +
                           std::to_string(k));
    }
    const ImuSample ideal = sequence.trajectory->IdealImu(sequence.ToSeconds(sequence.imu[k].t_ns));
    gyro[k] = sequence.imu[k].gyro - ideal.gyro - sequence.groundtruth[k].bg;
    accel[k] = sequence.imu[k].accel - ideal.accel - sequence.groundtruth[k].ba;
  }
  ImuResidualStats stats;
  stats.samples = static_cast<int>(n);
  stats.rate_hz = static_cast<double>(n - 1) / NsToSeconds(sequence.imu.back().t_ns - sequence.imu.front().t_ns);
  stats.gyro = Analyze(gyro, stats.rate_hz, options);
  stats.accel = Analyze(accel, stats.rate_hz, options);
  return stats;
}

}  // namespace vio::sim
