#!/usr/bin/env python3
"""Per-stage processor time of vio_run runs: median and p99 of every CPU column of timing.csv.

usage: timing_table.py RUN_DIR [RUN_DIR ...] [--by_minute]

Each RUN_DIR is a vio_run --out folder (timing.csv, summary.json), or for --by_minute also a
vio_estimator_bench --out folder (frames.csv). Frontend steps are over the
frames the tracker processed; estimator steps over the frames the estimator tracked. With several
runs, rows are pooled. --by_minute prints the frame's CPU time per minute of data instead (flat-cost
check of a long run).
"""
import csv
import json
import math
import os
import sys



def percentile(values, q):
    """Linear interpolation between order statistics (vio::Percentile's definition)."""
    if not values:
        return math.nan
    v = sorted(values)
    pos = q * (len(v) - 1)
    lo = int(math.floor(pos))
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


def read_rows(run):
    with open(os.path.join(run, "timing.csv")) as f:
        lines = f.read().splitlines()
    header = lines[0].lstrip("#").split(",")
    return [dict(zip(header, row)) for row in csv.reader(lines[1:])]


def estimator_bench_by_minute(run):
    """vio_estimator_bench's frames.csv: the estimator alone on a feature-level sequence."""
    # A run still in progress may end in a partly written line.
    rows = [r for r in csv.DictReader(open(os.path.join(run, "frames.csv"))) if None not in r.values()]
    t0 = float(rows[0]["t_cam"])
    minutes = {}
    for r in rows:
        minutes.setdefault(int((float(r["t_cam"]) - t0) // 60), []).append(r)
    print("%s (estimator alone)\n| minute | frames | solve CPU median (ms) | p99 | AddFrame wall median | landmarks median "
          "| iterations mean |" % run)
    print("|---|---|---|---|---|---|---|")
    for m in sorted(minutes):
        col = lambda k: [float(r[k]) for r in minutes[m]]
        print("| %d | %d | %.2f | %.2f | %.2f | %.0f | %.2f |" % (
            m + 1, len(minutes[m]), percentile(col("solve_cpu_ms"), 0.5), percentile(col("solve_cpu_ms"), 0.99),
            percentile(col("total_ms"), 0.5), percentile(col("landmarks"), 0.5),
            sum(col("iterations")) / len(minutes[m])))


def by_minute(runs):
    for run in runs:
        if os.path.exists(os.path.join(run, "frames.csv")):
            estimator_bench_by_minute(run)
            continue
        rows = read_rows(run)
        t0 = int(rows[0]["t_cam_ns"])
        minutes = {}
        for r in rows:
            if r["stage"] != "tracking":
                continue
            minute = (int(r["t_cam_ns"]) - t0) // (60 * 10**9)
            minutes.setdefault(minute, []).append(r)
        print("%s\n| minute | frames | frame CPU median (ms) | p99 | frontend median | estimator median | landmarks median |" % run)
        print("|---|---|---|---|---|---|---|")
        for m in sorted(minutes):
            rs = minutes[m]
            col = lambda k: [float(r[k]) for r in rs]
            print("| %d | %d | %.2f | %.2f | %.2f | %.2f | %.0f |" % (
                m + 1, len(rs), percentile(col("total_cpu_ms"), 0.5), percentile(col("total_cpu_ms"), 0.99),
                percentile(col("frontend_cpu_ms"), 0.5), percentile(col("estimator_cpu_ms"), 0.5),
                percentile(col("landmarks"), 0.5)))


def table(runs):
    rows = [r for run in runs for r in read_rows(run)]
    tracked = [r for r in rows if r["stage"] == "tracking"]
    print("| stage (CPU ms of the pipeline thread) | frames | median | p99 |")
    print("|---|---|---|---|")
    line = lambda name, rs, key: print("| %s | %d | %.2f | %.2f |" % (
        name, len(rs), percentile([float(r[key]) for r in rs], 0.5), percentile([float(r[key]) for r in rs], 0.99)))
    line("frame, all frames", rows, "total_cpu_ms")
    line("frame, tracking", tracked, "total_cpu_ms")
    line("frontend", rows, "frontend_cpu_ms")
    line("estimator (tracking)", tracked, "estimator_cpu_ms")
    line("solve (tracking)", tracked, "solve_cpu_ms")
    for r in tracked:
        r["other_cpu_ms"] = float(r["estimator_cpu_ms"]) - float(r["solve_cpu_ms"])
    line("estimator besides the solve: problem build, triangulation, outliers, marginalization", tracked,
         "other_cpu_ms")
    line("landmarks per solve (count)", tracked, "landmarks")
    line("solver iterations (count)", tracked, "iterations")
    for run in runs:
        s = json.load(open(os.path.join(run, "summary.json")))
        ev = s.get("evaluation") or {}
        err = s.get("calibration_error") or {}
        print("%s: ATE %s m, td err %s ms, rot err %s deg, trans err %s m, resets %d, %.2fx real time (wall)" % (
            run, ev.get("ate_rmse_m"), err.get("td_ms"), err.get("rotation_deg"), err.get("translation_m"),
            s["resets"], s["speed"]["x_real_time"]))


def main(argv):
    runs = [a for a in argv if not a.startswith("--")]
    if not runs:
        print(__doc__, file=sys.stderr)
        return 2
    by_minute(runs) if "--by_minute" in argv else table(runs)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
