#!/usr/bin/env python3
"""Fits the IMU error model of a vio_sim scenario (imu.vibration, imu.bias_instability) to a real IMU.

The real residuals come from `vio_sim --imu_from IMU --fuse_imu=false --imu_residuals` (real IMU minus the groundtruth
spline's ideal IMU); the model's from `vio_sim --imu_residuals` on the scenario along the same
groundtruth. Only statistics the spline cannot distort are fitted: vibration mode m's per-axis std
to band m of the bands from 5 Hz up (per axis), the bias instability's std to the open-loop error
over the longest window. Fixed-point iteration of multiplicative updates; it rewrites the lines
between '# FIT BEGIN' and '# FIT END' of the scenario (the mode frequencies, bandwidths and the
correlation time stay as written there).

  tools/sim/fit_imu_error_model.py --vio_sim build/tools/sim/vio_sim \
      --scenario configs/sim/euroc_room_real_imu_model.yaml \
      --groundtruth ../shared/data/euroc_micro/mav0/state_groundtruth_estimate0/data.csv \
      --imu ../shared/data/euroc_micro/mav0/imu0/data.csv --knot_spacing_s 0.05
"""

import argparse
import math
import re
import subprocess
import tempfile

import yaml

SENSORS = {"gyro": "gyro rad/s", "accel": "accel m/s^2"}


def residuals(vio_sim, scenario, groundtruth, extra):
    """{sensor: {'bands': [(lo, (x, y, z))], 'open_loop': [(T, rms)]}} parsed from vio_sim's output."""
    with tempfile.TemporaryDirectory() as out:
        text = subprocess.run([vio_sim, "--scenario", scenario, "--out", out, "--trajectory", groundtruth,
                               "--features_only", "--imu_residuals"] + extra,
                              check=True, capture_output=True, text=True).stdout
    stats = {}
    for sensor, label in SENSORS.items():
        line = next(l for l in text.splitlines() if l.startswith(label + ":"))
        bands = [(float(lo), tuple(float(v) for v in axes.split()))
                 for lo, axes in re.findall(r" ([\d.]+)-[\d.]+ Hz [\d.]+ \(([\d. ]+)\)", line)]
        open_loop = [(float(t), float(v)) for v, t in re.findall(r" ([\d.]+) over ([\d.]+) s", line)]
        stats[sensor] = {"bands": [b for b in bands if b[0] >= 5.0], "open_loop": open_loop}
    return stats


def fit_block(imu):
    lines = ["  vibration:   # FIT BEGIN"]
    for m in imu["vibration"]:
        vec = lambda v: "[" + ", ".join("%.4g" % x for x in v) + "]"
        lines.append("    - {frequency_hz: %g, bandwidth_hz: %g, gyro_std: %s, accel_std: %s}" %
                     (m["frequency_hz"], m["bandwidth_hz"], vec(m["gyro_std"]), vec(m["accel_std"])))
    b = imu["bias_instability"]
    lines += ["  bias_instability:   # first-order Gauss-Markov, not part of the true biases",
              "    correlation_time_s: %g" % b["correlation_time_s"],
              "    gyro_std: [%s]" % ", ".join("%.4g" % x for x in b["gyro_std"]),
              "    accel_std: [%s]   # FIT END" % ", ".join("%.4g" % x for x in b["accel_std"])]
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--vio_sim", required=True)
    p.add_argument("--scenario", required=True)
    p.add_argument("--groundtruth", required=True)
    p.add_argument("--imu", required=True)
    p.add_argument("--knot_spacing_s", type=float, required=True)
    p.add_argument("--iterations", type=int, default=4)
    a = p.parse_args()

    real = residuals(a.vio_sim, a.scenario, a.groundtruth, ["--imu_from", a.imu, "--fuse_imu=false"])
    for it in range(a.iterations):
        text = open(a.scenario).read()
        imu = yaml.safe_load(text)["imu"]
        model = residuals(a.vio_sim, a.scenario, a.groundtruth, ["--knot_spacing_s", str(a.knot_spacing_s)])
        worst = 0.0
        for sensor in SENSORS:
            key = sensor + "_std"
            r, s = real[sensor], model[sensor]
            for mode, (_, real_axes), (_, sim_axes) in zip(imu["vibration"], r["bands"], s["bands"]):
                for axis in range(3):
                    ratio = real_axes[axis] / sim_axes[axis]
                    worst = max(worst, abs(ratio - 1.0))
                    mode[key][axis] *= ratio
            ratio = r["open_loop"][-1][1] / s["open_loop"][-1][1]
            worst = max(worst, abs(ratio - 1.0))
            imu["bias_instability"][key] = [x * ratio for x in imu["bias_instability"][key]]
        print("iteration %d: worst fitted statistic off by %.1f %%" % (it, 100.0 * worst))
        block = re.compile(r"  vibration:   # FIT BEGIN.*# FIT END", re.S)
        open(a.scenario, "w").write(block.sub(lambda _: fit_block(imu), text))


if __name__ == "__main__":
    main()
