#!/usr/bin/env python3
"""Tables of tools/real_imu/real_imu_table.sh.

    real_imu_table.py motion_start SEQUENCE_ROOT
        seconds from the first cam0 image until the body first moves faster than 0.1 m/s or turns
        faster than 10 deg/s (rendered groundtruth), i.e. the end of a static start
    real_imu_table.py runs OUT SEQUENCES_DIR "NAMES" "SHIFTS" REPEATS
        the vio_run table: per sequence and shift (means over repeats) data until initialized, the
        same counted from the motion start, ATE (SE3), the trajectory's scale error and the ATE under a
        Sim3 fit, final extrinsic rotation error, td error, extrinsic
        translation error and resets; then per sequence the means over shifts. Writes OUT/runs.csv.
        With OpenVINS runs in OUT/openvins/NAME/ate.json, a table of both at shift 0.
"""
import csv
import json
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "run"))
from run_summary import get  # noqa: E402

SPEED_M_S = 0.1
TURN_RAD_S = math.radians(10.0)
BASELINE_S = 0.1


def first_image_s(root):
    with open(os.path.join(root, "mav0", "cam0", "data.csv")) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                return int(line.split(",")[0]) * 1e-9
    raise SystemExit(root + ": cam0/data.csv lists no image")


def quat_angle(a, b):
    dot = abs(sum(x * y for x, y in zip(a, b)))
    return 2.0 * math.acos(min(1.0, dot))


def motion_start(root):
    """Seconds after the first image at which the groundtruth first moves or turns, judged over
    BASELINE_S: a groundtruth fused with the IMU (vio_sim --imu_from) holds its vibration, whose
    sample-to-sample rates exceed the thresholds while the platform stands still."""
    t0 = first_image_s(root)
    ref = None
    with open(os.path.join(root, "mav0", "state_groundtruth_estimate0", "data.csv")) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            v = [float(x) for x in line.split(",")]
            t, p, q = v[0] * 1e-9, v[1:4], v[4:8]
            if ref is None:
                ref = (t, p, q)
                continue
            dt = t - ref[0]
            if dt < BASELINE_S:
                continue
            speed = math.dist(p, ref[1]) / dt
            turning = quat_angle(q, ref[2]) / dt > TURN_RAD_S
            if t >= t0 and (speed > SPEED_M_S or turning):
                return max(0.0, ref[0] - t0)
            ref = (t, p, q)
    return 0.0


def mean(values):
    values = [v for v in values if v is not None]
    return statistics.mean(values) if values else None


def fmt(v, spec):
    return "-" if v is None else spec.format(v)


def runs(out, sequences_dir, names, shifts, repeats):
    rows = []
    for name in names:
        start = motion_start(os.path.join(sequences_dir, name))
        for s in shifts:
            for r in range(repeats):
                path = os.path.join(out, "runs", f"{name}_{s}_r{r}", "summary.json")
                row = dict(sequence=name, shift_ms=float(s), repeat=r, motion_start_s=start)
                if os.path.exists(path):
                    j = json.load(open(path))
                    init_s = get(j, "init", "data_time_s")
                    trans = get(j, "calibration_error", "translation_m")
                    row.update(initialized=get(j, "init", "initialized"), init_data_s=init_s,
                               init_after_motion_s=None if init_s is None else init_s - start,
                               ate_m=get(j, "evaluation", "ate_rmse_m"),
                               scale_err_pct=get(j, "evaluation", "scale_error_percent"),
                               ate_sim3_m=get(j, "evaluation", "sim3_ate_rmse_m"),
                               rot_err_deg=get(j, "calibration_error", "rotation_deg"),
                               td_err_ms=get(j, "calibration_error", "td_ms"),
                               trans_err_cm=None if trans is None else 100.0 * trans,
                               resets=j.get("resets"), x_real_time=get(j, "speed", "x_real_time"))
                rows.append(row)
    columns = ["sequence", "shift_ms", "repeat", "motion_start_s", "initialized", "init_data_s",
               "init_after_motion_s", "ate_m", "scale_err_pct", "ate_sim3_m", "rot_err_deg", "td_err_ms", "trans_err_cm", "resets", "x_real_time"]
    with open(os.path.join(out, "runs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, restval="")
        w.writeheader()
        w.writerows(rows)

    metrics = [("data until initialized s", "init_data_s", "{:.1f}"),
               ("initialized after motion start s", "init_after_motion_s", "{:.1f}"),
               ("ATE m (SE3)", "ate_m", "{:.4f}"),
               ("trajectory scale error % (Sim3 fit; + = too small)", "scale_err_pct", "{:+.2f}"),
               ("ATE m (Sim3)", "ate_sim3_m", "{:.4f}"),
               ("final extrinsic rotation error deg", "rot_err_deg", "{:.3f}"),
               ("td error ms", "td_err_ms", "{:+.2f}"),
               ("extrinsic translation error cm", "trans_err_cm", "{:.1f}"),
               ("resets", "resets", "{:.1f}")]
    keys = [(n, float(s)) for n in names for s in shifts]
    cell = {}
    for n, s in keys:
        group = [r for r in rows if r["sequence"] == n and r["shift_ms"] == s]
        cell[(n, s)] = {m: mean([r.get(m) for r in group]) for _, m, _ in metrics}
    print("vio_run, no prior on extrinsics or td (means over %d repeat(s); motion starts %s):" % (
        repeats, ", ".join("%s %.1f s" % (n, motion_start(os.path.join(sequences_dir, n))) for n in names)))
    print()
    print("| | " + " | ".join("%s %+.0f ms" % k for k in keys) + " |")
    print("|---|" + "---|" * len(keys))
    for label, m, spec in metrics:
        print("| %s | %s |" % (label, " | ".join(fmt(cell[k][m], spec) for k in keys)))
    print()
    print("Means over shifts (|td error|):")
    print()
    print("| sequence | init after motion s | ATE m | scale % | ATE Sim3 m | rot deg | abs td ms | trans cm | resets (total) "
          "| runs |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in names:
        group = [r for r in rows if r["sequence"] == n]
        td = [abs(r["td_err_ms"]) for r in group if r.get("td_err_ms") is not None]
        resets = [r["resets"] for r in group if r.get("resets") is not None]
        print("| %s | %s | %s | %s | %s | %s | %s | %s | %d | %d |" % (
            n, fmt(mean([r.get("init_after_motion_s") for r in group]), "{:.1f}"),
            fmt(mean([r.get("ate_m") for r in group]), "{:.4f}"),
            fmt(mean([r.get("scale_err_pct") for r in group]), "{:+.2f}"),
            fmt(mean([r.get("ate_sim3_m") for r in group]), "{:.4f}"), fmt(mean([r.get("rot_err_deg") for r in group]), "{:.3f}"),
            fmt(mean(td), "{:.2f}"), fmt(mean([r.get("trans_err_cm") for r in group]), "{:.1f}"), sum(resets),
            len([r for r in group if r.get("initialized") is not None])))
    peer_table(out, names, rows)


def peer_table(out, names, rows):
    """OpenVINS (OUT/openvins/NAME/ate.json, shift 0) next to vio_run's shift-0 runs, if it ran."""
    peers = {n: os.path.join(out, "openvins", n, "ate.json") for n in names}
    peers = {n: json.load(open(p)) for n, p in peers.items() if os.path.exists(p)}
    if not peers:
        return
    print()
    print("Side by side at shift 0 (OpenVINS: the true extrinsic and intrinsics as prior, td prior 0, online "
          "calibration; vio_run: no prior; scale error + = too small):")
    print()
    print("| sequence | OpenVINS ATE m (SE3) | scale % | ATE m (Sim3) | vio_run ATE m (SE3) | scale % | ATE m (Sim3) |")
    print("|---|---|---|---|---|---|---|")
    for n, ov in peers.items():
        ours = [r for r in rows if r["sequence"] == n and r["shift_ms"] == 0.0]
        print("| %s | %s | %s | %s | %s | %s | %s |" % (
            n, fmt(ov.get("ate_rmse_m"), "{:.4f}"), fmt(ov.get("scale_error_percent"), "{:+.2f}"),
            fmt(ov.get("sim3_ate_rmse_m"), "{:.4f}"), fmt(mean([r.get("ate_m") for r in ours]), "{:.4f}"),
            fmt(mean([r.get("scale_err_pct") for r in ours]), "{:+.2f}"),
            fmt(mean([r.get("ate_sim3_m") for r in ours]), "{:.4f}")))


def main(argv):
    if len(argv) == 3 and argv[1] == "motion_start":
        print("%.1f" % motion_start(argv[2]))
    elif len(argv) == 7 and argv[1] == "runs":
        runs(argv[2], argv[3], argv[4].split(), argv[5].split(), int(argv[6]))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
