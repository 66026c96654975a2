#pragma once
// Time conventions of the whole project.
//
// * At I/O boundaries (files, sensor drivers) time is int64 nanoseconds (`t_ns`).
// * Inside the maths time is double seconds (`t`).
//
// Camera-IMU time offset `td` (seconds, VINS-Mono's sign convention):
//   an image stamped `t_cam` (camera clock) was taken at IMU time `t_cam + td`.
// Consequently, adding X ms to every camera stamp of a sequence changes its true `td`
// by -X ms (tools/timeshift writes such sequences). Huang, Liu & Wan's `t_d` is -td.

#include <cstdint>
#include <limits>

namespace vio {

using TimestampNs = std::int64_t;

constexpr double kNsPerSecond = 1e9;

inline double NsToSeconds(TimestampNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }

/// Rounds to the nearest nanosecond.
inline TimestampNs SecondsToNs(double t) {
  return static_cast<TimestampNs>(t >= 0.0 ? t * kNsPerSecond + 0.5 : t * kNsPerSecond - 0.5);
}

/// IMU-clock time at which an image stamped `t_cam` (camera clock) was exposed.
inline double CameraToImuTime(double t_cam, double td) { return t_cam + td; }

}  // namespace vio
