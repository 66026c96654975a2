#!/usr/bin/env python3
"""How well the motion rendered in hybrid sequences agrees with their real accelerometer.

For each hybrid (vio_sim --imu_from; its state_groundtruth_estimate0 rows share the IMU's stamps) the
rendered world acceleration (the groundtruth velocity's finite difference) is compared with the real
accelerometer's, R_w_b (accel - ba) + g. Plots a stretch of both (25 ms moving averages, which hide
the rotor vibration) and the RMS of their difference per frequency band. Typical use: the groundtruth
spline alone (--fuse_imu=false) against the fused motion.

  tools/real_imu/plot_hybrid_agreement.py --out agreement.png \\
      --hybrid 'groundtruth spline=DIR_A' --hybrid 'fused with the IMU=DIR_B' [--from_s 40 --span_s 3]
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

BANDS_HZ = [(0.0, 2.0), (2.0, 5.0), (5.0, 10.0), (10.0, 20.0)]
GRAVITY_W = np.array([0.0, 0.0, -9.81])


def rotate(q_wxyz, v):
    """Rotates each row of v by the matching unit quaternion (w, x, y, z)."""
    w, u = q_wxyz[:, :1], q_wxyz[:, 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def accelerations(root):
    """(t s, rendered a_w, accelerometer a_w) at the IMU stamps, both m/s^2."""
    gt = np.loadtxt(os.path.join(root, "mav0", "state_groundtruth_estimate0", "data.csv"), delimiter=",", comments="#")
    imu = np.loadtxt(os.path.join(root, "mav0", "imu0", "data.csv"), delimiter=",", comments="#")
    n = min(len(gt), len(imu))
    if not np.array_equal(gt[:n, 0], imu[:n, 0]):
        raise SystemExit(root + ": groundtruth rows do not share the IMU's stamps (not a vio_sim hybrid?)")
    t = (imu[:n, 0] - imu[0, 0]) * 1e-9
    q = gt[:n, 4:8] / np.linalg.norm(gt[:n, 4:8], axis=1, keepdims=True)
    measured = rotate(q, imu[:n, 4:7] - gt[:n, 14:17]) + GRAVITY_W
    rendered = np.gradient(gt[:n, 8:11], t, axis=0)
    return t, rendered, measured


def band_rms(t, difference):
    """RMS of the difference (all axes) within each band of BANDS_HZ."""
    dt = np.median(np.diff(t))
    spectrum = np.fft.rfft(difference - difference.mean(axis=0), axis=0)
    freq = np.fft.rfftfreq(len(difference), dt)
    power = np.sum(np.abs(spectrum) ** 2, axis=1) * 2.0 / len(difference) ** 2
    return [np.sqrt(power[(freq >= lo) & (freq < hi)].sum()) for lo, hi in BANDS_HZ]


def smooth(x, samples):
    kernel = np.ones(samples) / samples
    return np.stack([np.convolve(x[:, k], kernel, mode="same") for k in range(x.shape[1])], axis=1)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--hybrid", action="append", required=True, help="LABEL=SEQUENCE_ROOT (repeatable)")
    p.add_argument("--out", required=True)
    p.add_argument("--from_s", type=float, default=40.0)
    p.add_argument("--span_s", type=float, default=3.0)
    p.add_argument("--axis", type=int, default=0, help="world axis shown in the time plot (0 = x)")
    a = p.parse_args()

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7))
    width = 0.8 / len(a.hybrid)
    for i, spec in enumerate(a.hybrid):
        label, root = spec.rsplit("=", 1)
        t, rendered, measured = accelerations(root)
        shown = (t >= a.from_s) & (t <= a.from_s + a.span_s)
        average = max(1, int(round(0.025 / np.median(np.diff(t)))))
        if i == 0:
            top.plot(t[shown], smooth(measured, average)[shown, a.axis], "k-", lw=1.5, label="real accelerometer")
        top.plot(t[shown], smooth(rendered, average)[shown, a.axis], lw=1.0, label="rendered: " + label)
        rms = band_rms(t, rendered - measured)
        print("%s: RMS(rendered - accelerometer) per band: %s" % (
            label, ", ".join("%g-%g Hz %.4f" % (lo, hi, r) for (lo, hi), r in zip(BANDS_HZ, rms))))
        bottom.bar(np.arange(len(BANDS_HZ)) + i * width, rms, width, label=label)
    top.set_xlabel("time since the first IMU sample (s)")
    top.set_ylabel("world acceleration, axis %d (m/s^2)" % a.axis)
    top.legend(fontsize=8)
    top.set_title("rendered motion against the real accelerometer (25 ms averages)")
    bottom.set_xticks(np.arange(len(BANDS_HZ)) + 0.4 - width / 2)
    bottom.set_xticklabels(["%g-%g Hz" % b for b in BANDS_HZ])
    bottom.set_ylabel("RMS of rendered - accelerometer (m/s^2)")
    bottom.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("wrote " + a.out)


if __name__ == "__main__":
    main()
