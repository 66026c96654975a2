#pragma once
// Pose trajectories on disk: TUM text and EuRoC CSV.
//
// TUM:   "t[s] tx ty tz qx qy qz qw", whitespace separated, '#' starts a comment line. Seconds may be
//        written in any decimal or scientific form ("1403715273.26214", "1.403715278862139940e+09");
//        they are converted to nanoseconds exactly from the text, never through a double.
// EuRoC: "t[ns],px,py,pz,qw,qx,qy,qz[,vx,vy,vz,bwx,bwy,bwz,bax,bay,baz]", the columns of
//        state_groundtruth_estimate0/data.csv (read and written through vio/io/euroc.h).
//
// Every pose is T_w_b: the body (IMU) frame b in the world frame w. Stamps strictly increase.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "vio/core/se3.h"
#include "vio/core/status.h"
#include "vio/core/time.h"

namespace vio::io {

struct StampedPose {
  TimestampNs t_ns = 0;
  Pose T_w_b;  ///< Body in world: p_w = T_w_b * p_b.
};

/// Poses in strictly increasing time.
using Trajectory = std::vector<StampedPose>;

enum class TrajectoryFormat { kTum, kEurocCsv };

/// Format of a trajectory file from its first data line: commas mean EuRoC CSV, otherwise TUM.
StatusOr<TrajectoryFormat> DetectTrajectoryFormat(const std::string& path);

/// Reads a TUM or EuRoC CSV file (auto-detected). Errors read "<file>:<line>: <field>: <reason>".
/// TUM rows with more than 8 columns (e.g. covariance columns) keep the first 8 and log a warning.
StatusOr<Trajectory> ReadTrajectory(const std::string& path);

/// Converts decimal seconds text ("12.5", "-3", "1.4e+09") to nanoseconds, rounding half away
/// from zero on the text's exact value. Errors (not a number, out of int64 range) name nothing;
/// the caller adds file, line and field.
StatusOr<TimestampNs> ParseSecondsToNs(std::string_view text);

/// Nanoseconds as exact decimal seconds with 9 fractional digits ("1403715273.262140000").
std::string FormatNsAsSeconds(TimestampNs t_ns);

/// Writes TUM text with a "# timestamp(s) tx ty tz qx qy qz qw" header; values round-trip exactly.
Status WriteTum(const std::string& path, const Trajectory& trajectory);

/// Velocity and IMU biases of one pose, for the 17-column EuRoC file.
struct VelocityAndBiases {
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();  ///< m/s, in w
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();     ///< gyro bias, rad/s, in b
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();     ///< accelerometer bias, m/s^2, in b
};

/// Writes EuRoC CSV: pose columns only when `states` is empty, all 17 columns otherwise
/// (then `states[i]` belongs to `trajectory[i]` and the sizes must match).
Status WriteEurocCsv(const std::string& path, const Trajectory& trajectory,
                     const std::vector<VelocityAndBiases>& states = {});

}  // namespace vio::io
