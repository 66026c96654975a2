#!/usr/bin/env python3
"""Plots msckf_nees's nees.csv: the Monte-Carlo mean of the IMU pose NEES against the 95 % band.

usage: plot_nees.py NEES_CSV OUT_PNG [--title TEXT]   (run with the venv: .venv/batch/bin/python)
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("nees_csv")
    parser.add_argument("out_png")
    parser.add_argument("--title", default="MSCKF: IMU pose NEES")
    args = parser.parse_args()
    rows = list(csv.DictReader(open(args.nees_csv)))
    t = [float(r["t_s"]) for r in rows]
    mean = [float(r["mean_nees"]) for r in rows]
    lower, upper, runs = float(rows[0]["lower"]), float(rows[0]["upper"]), int(rows[0]["runs"])
    inside = sum(lower <= m <= upper for m in mean) / len(mean)
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(t, mean, lw=1.0, label="mean NEES over %d runs (6 dof)" % runs)
    ax.axhspan(lower, upper, color="tab:green", alpha=0.2, label="95 %% band [%.2f, %.2f]" % (lower, upper))
    ax.axhline(6.0, color="k", lw=0.6, ls="--", label="expected (6)")
    ax.set_xlabel("time since start (s)")
    ax.set_ylabel("pose NEES")
    ax.set_title("%s: %.0f %% of the frames inside the band" % (args.title, 100 * inside))
    ax.set_ylim(0, max(3 * upper, min(max(mean), 40)))
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(args.out_png, dpi=120)
    print("%s: %.1f %% inside [%.2f, %.2f]" % (args.out_png, 100 * inside, lower, upper))


if __name__ == "__main__":
    main()
