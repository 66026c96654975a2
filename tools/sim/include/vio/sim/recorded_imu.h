#pragma once
// Hybrid sequences: images rendered along a real groundtruth, paired with the real IMU that flew it.
//
// The rendered motion is a spline fitted to the groundtruth, so it must follow the groundtruth as
// closely as the groundtruth follows the IMU: the knots are set as dense as the groundtruth's rate
// (0.05 s for a 20 Hz file, 0.025 s at 40 Hz; the default 0.1 s departs from the real gyro by
// 0.23 deg median over 0.2 s on V1_01).
//
// Clocks. A groundtruth file's stamps need not be the IMU's: on EuRoC V1_01 (vicon2gt) and V1_02 the
// groundtruth agrees best with the gyro when its stamps are read about 1.0 ms earlier. The hybrid
// measures that offset (EstimateGroundtruthDelay) and writes the whole sequence on the IMU's clock:
// the spline's t = 0, stated on the groundtruth's clock, is moved by the offset, so images are
// rendered at the IMU-clock instant of their exposure, the written groundtruth is on the IMU clock,
// and the commanded td (vio_sim --td_ms) is the true td, with no correction left to the user.
// The groundtruth's bias columns become the true biases (groundtruth rows and truth.yaml).
//
// Between its poses the groundtruth misses motion the IMU felt; the rendered motion is therefore the
// groundtruth fused with the IMU (vio/sim/groundtruth_fusion.h) and splined with knots at the IMU's
// interval, unless fuse_imu is off (the groundtruth alone, as the IMU's error statistics need it).

#include <string>
#include <vector>

#include "vio/core/status.h"
#include "vio/core/time.h"
#include "vio/io/euroc.h"
#include "vio/sim/groundtruth_fusion.h"
#include "vio/sim/simulator.h"
#include "vio/sim/trajectory.h"

namespace vio::sim {

struct HybridImuOptions {
  std::string imu_path;   ///< EuRoC imu0/data.csv recorded along the groundtruth.
  double window_s = 0.2;  ///< Length of the windows over which rotations are compared.
  /// ... and velocity changes: short enough to see the motion between poses 25-50 ms apart (over
  /// 0.2 s both the fused and the groundtruth's motion agree only to the accelerometer's bias error).
  double accel_window_s = 0.02;
  double max_delay_s = 0.02;  ///< Search range of the groundtruth-vs-IMU clock offset.
  /// A hybrid whose median window error exceeds this is refused: the IMU is not the one that flew the
  /// groundtruth (another sequence, a shifted file). Dense knots give about 0.05 deg on EuRoC.
  double max_median_error_deg = 0.2;
  /// Render along the groundtruth fused with the IMU (the default), or along the groundtruth's own
  /// spline (knots at its interval): for measuring the IMU against the groundtruth
  /// (vio/sim/imu_residuals.h), which the fused motion would absorb.
  bool fuse_imu = true;
  GroundtruthFusionOptions fusion;

  Status Validate() const;
};

/// How well the trajectory's rotation agrees with a gyro: over consecutive windows of window_s, the
/// angle between the trajectory's relative rotation and the integrated (gyro - bias).
struct GyroAgreement {
  int windows = 0;
  double median_deg = 0.0;
  double max_deg = 0.0;
  double rms_deg = 0.0;
};

/// How well the trajectory's translation agrees with an accelerometer: over consecutive windows of
/// window_s, the norm of the trajectory's velocity change less the integrated world acceleration
/// R_w_b (accel - ba) + g (R_w_b the trajectory's).
struct AccelAgreement {
  int windows = 0;
  double median_m_s = 0.0;
  double max_m_s = 0.0;
  double rms_m_s = 0.0;
};

/// Samples at absolute stamps; the trajectory's t = 0 is origin_ns. Windows lie within the span of
/// both. Biases as in RecordedImu (empty: zero).
GyroAgreement MeasureGyroAgreement(const Trajectory& trajectory, TimestampNs origin_ns, const RecordedImu& imu,
                                   double window_s);
AccelAgreement MeasureAccelAgreement(const Trajectory& trajectory, TimestampNs origin_ns, const RecordedImu& imu,
                                     double window_s);

/// The offset d (s) such that groundtruth stamp s was taken at IMU time s - d: the d minimizing the
/// RMS window error with the trajectory's origin at groundtruth_origin_ns - d, searched in
/// [-max_delay_s, max_delay_s] (0.1 ms grid, then a parabola through the best three). An error when
/// the minimum lies on the boundary of the range.
StatusOr<double> EstimateGroundtruthDelay(const Trajectory& trajectory, TimestampNs groundtruth_origin_ns,
                                          const RecordedImu& imu, double window_s, double max_delay_s);

/// What SimulateHybrid did.
struct HybridReport {
  bool fused = false;                ///< HybridImuOptions::fuse_imu.
  double knot_spacing_s = 0.0;       ///< The IMU's median interval when fused, else the groundtruth's.
  double groundtruth_delay_s = 0.0;  ///< EstimateGroundtruthDelay's d.
  GyroAgreement agreement;           ///< Of the written sequence (IMU clock).
  AccelAgreement accel_agreement;    ///< Likewise.
  int imu_samples = 0;
};

/// The scenario (its trajectory must be a groundtruth file) with the IMU of options.imu_path over the
/// rendered span in place of the simulated one. The clock offset is measured on a spline with knots
/// at the groundtruth's median interval, the motion then fused (fuse_imu) and splined at the IMU's
/// (the scenario's knot_spacing_s is replaced); a zero spline duration means to the end of the
/// groundtruth or of the IMU, whichever comes first. Errors name the file: unreadable, an IMU that
/// does not cover the span, or one that disagrees with the groundtruth's motion.
StatusOr<SimulatedSequence> SimulateHybrid(Scenario scenario, const HybridImuOptions& options, HybridReport* report);

}  // namespace vio::sim
