#!/usr/bin/env python3
"""Markdown table of a vio_init_bench output folder: one row per camera-stamp shift and an overall row.

    tools/init_bench/bench_table.py OUT/bench/summary.json OUT/bench/runs.csv

Medians are vio_init_bench's (over initialized runs, summary.json); attempt times are medians over
successful runs of the last attempt's stage times (runs.csv). Then the failures by reason (a run
that initialized with an error beyond a success limit counts as initialized_outside_success_limits).
"""
import csv
import json
import statistics
import sys


def fmt(value, spec, factor=1.0):
    return "-" if value is None else spec.format(factor * value)


def median_ms(rows, keys):
    values = [sum(float(r[k]) for k in keys) for r in rows]
    return statistics.median(values) if values else None


def main(summary_path, runs_path):
    summary = json.load(open(summary_path))
    rows = list(csv.DictReader(open(runs_path)))
    print("| shift ms | runs | success | time to init s | rot deg | trans cm | td ms | scale % | gravity deg"
          " | bg mrad/s | ba m/s^2 | attempt ms (sfm+joint) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    groups = sorted(summary["per_shift_ms"].items(), key=lambda kv: float(kv[0])) + [("all", summary["overall"])]
    for key, s in groups:
        ok = [r for r in rows if r["success"] == "1" and (key == "all" or float(r["shift_ms"]) == float(key))]
        attempt = "-"
        if ok:
            attempt = "{:.0f} ({:.0f}+{:.0f})".format(
                median_ms(ok, ("sfm_ms", "gyro_ms", "joint_ms", "linear_ms", "refine_ms")),
                median_ms(ok, ("sfm_ms",)), median_ms(ok, ("joint_ms",)))
        print("| {} | {} | {:.0f}% | {} | {} | {} | {} | {} | {} | {} | {} | {} |".format(
            key, s["runs"], 100.0 * s["success_rate"], fmt(s["time_to_init_s_median"], "{:.1f}"),
            fmt(s["rot_err_deg"], "{:.3f}"), fmt(s["trans_err_m"], "{:.2f}", 100.0), fmt(s["td_err_ms"], "{:.2f}"),
            fmt(s["scale_err_pct"], "{:.2f}"), fmt(s["gravity_err_deg"], "{:.3f}"),
            fmt(s.get("bg_err_rad_s"), "{:.2f}", 1e3), fmt(s.get("ba_err_m_s2"), "{:.3f}"), attempt))
    failures = failures_by_reason(rows)
    print("failures by reason:", failures if failures else "none")


def failures_by_reason(rows):
    """Count of the unsuccessful runs.csv rows by reason."""
    failures = {}
    for r in rows:
        if r["success"] != "1":
            # An initialized run that misses a success limit has no initializer reason.
            reason = "initialized_outside_success_limits" if r["reason"] == "none" else r["reason"]
            failures[reason] = failures.get(reason, 0) + 1
    return failures


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
