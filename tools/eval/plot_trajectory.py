#!/usr/bin/env python3
"""Plots ground truth against an aligned estimate: top view (x-y) and x, y, z over time.

The estimate should already be aligned, e.g. written by
    vio_eval --groundtruth GT --estimate EST --align se3 --aligned_tum aligned.txt
so that this script does no maths of its own. Either file may be TUM text or EuRoC CSV.

Usage: plot_trajectory.py --groundtruth GT --estimate aligned.txt [--out plot.png] [--title TEXT]
Needs python3 with numpy and matplotlib.
"""

import argparse
import sys

import numpy as np


def read_positions(path):
    """Returns (t in seconds, Nx3 positions) of a TUM or EuRoC CSV trajectory."""
    stamps, positions = [], []
    with open(path, encoding="utf-8") as f:
        for line_number, line in enumerate(f, start=1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            fields = text.split(",") if "," in text else text.split()
            if len(fields) < 4:
                sys.exit(f"{path}:{line_number}: expected at least 4 columns, got {len(fields)}")
            try:
                values = [float(v) for v in fields[:4]]
            except ValueError as error:
                sys.exit(f"{path}:{line_number}: {error}")
            # EuRoC stamps are integer nanoseconds, TUM stamps seconds.
            stamps.append(values[0] * 1e-9 if "," in text else values[0])
            positions.append(values[1:4])
    if not stamps:
        sys.exit(f"{path}: no poses")
    return np.asarray(stamps), np.asarray(positions)


def draw_top_view(ax, p_gt, p_est):
    """Ground truth (black, its start a dot) and the aligned estimate (red) seen from above (x-y)."""
    ax.plot(p_gt[:, 0], p_gt[:, 1], "k-", label="ground truth")
    ax.plot(p_est[:, 0], p_est[:, 1], "r-", label="estimate (aligned)")
    ax.plot(p_gt[0, 0], p_gt[0, 1], "ko")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--groundtruth", required=True)
    parser.add_argument("--estimate", required=True, help="aligned estimate (see vio_eval --aligned_tum)")
    parser.add_argument("--out", default="", help="image file to write; shows a window when empty")
    parser.add_argument("--title", default="")
    args = parser.parse_args()

    import matplotlib
    if args.out:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_gt, p_gt = read_positions(args.groundtruth)
    t_est, p_est = read_positions(args.estimate)
    t0 = min(t_gt[0], t_est[0])

    figure = plt.figure(figsize=(12, 7))
    top = figure.add_subplot(1, 2, 1)
    draw_top_view(top, p_gt, p_est)
    top.set_title("top view")
    top.legend()
    for axis, name in enumerate("xyz"):
        ax = figure.add_subplot(3, 2, 2 * axis + 2)
        ax.plot(t_gt - t0, p_gt[:, axis], "k-")
        ax.plot(t_est - t0, p_est[:, axis], "r-")
        ax.set_ylabel(f"{name} [m]")
        if axis == 2:
            ax.set_xlabel("t [s]")
    if args.title:
        figure.suptitle(args.title)
    figure.tight_layout()
    if args.out:
        figure.savefig(args.out, dpi=120)
    else:
        plt.show()


if __name__ == "__main__":
    main()
