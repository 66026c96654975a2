#!/usr/bin/env python3
"""Soak figures from a vio_run summary.json: resident memory and per-frame time per minute of data.

    plot_soak.py SUMMARY_JSON OUT_PNG

Prints one line per minute (current and peak RSS, the part of it vio_run's recorder holds (the
trajectory and the per-frame times kept for the end of the run), RSS without it, mean wall and
processor ms per frame), the growth after the first minute, and writes a two-panel plot (matplotlib, from the batch venv or
the system). The processor time is the pipeline thread's (CLOCK_THREAD_CPUTIME_ID), which other
processes' load does not inflate; the wall time does depend on the load.
"""
import json
import sys


def main():
    summary_path, png_path = sys.argv[1], sys.argv[2]
    s = json.load(open(summary_path))
    mem, speed = s["memory"], s["speed"]
    rss = mem["rss_mb_by_data_minute"]
    recorder = mem["recorder_mb_by_data_minute"]
    rest = [r - h for r, h in zip(rss, recorder)]
    peak = mem["peak_rss_mb_by_data_minute"]
    wall = speed["frame_ms_mean_by_data_minute"]
    cpu = speed["frame_cpu_ms_mean_by_data_minute"]
    print("minute  rss_MiB  peak_MiB  recorder_MiB  rss_less_recorder_MiB  frame_wall_ms  frame_cpu_ms")
    for i, (r, p, h, w, c) in enumerate(zip(rss, peak, recorder, wall, cpu)):
        print("%6d  %7.1f  %8.1f  %12.2f  %21.1f  %13.2f  %12.2f" % (i + 1, r, p, h, r - h, w, c))
    if len(rss) >= 3:
        for name, values in (("RSS", rss), ("RSS less the recorder", rest)):
            later = values[1:]
            print("%s after minute 1: %.1f to %.1f MiB (last - second minute: %+.1f MiB)"
                  % (name, min(later), max(later), values[-1] - values[1]))
        half = len(cpu) // 2
        first, second = cpu[1:half], cpu[half:]
        if first and second:
            print("processor ms per frame: minutes 2-%d mean %.2f, minutes %d-%d mean %.2f (ratio %.3f)"
                  % (half, sum(first) / len(first), half + 1, len(cpu), sum(second) / len(second),
                     (sum(second) / len(second)) / (sum(first) / len(first))))
    print("resets %d; %.0f s of data in %.0f s wall" % (s["resets"], speed["data_s"], speed["wall_s"]))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not available: no plot (scripts/install_batch_deps.sh, then .venv/batch/bin/python)")
        return
    minutes = list(range(1, len(rss) + 1))
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    a.plot(minutes, rss, "o-", label="RSS at the end of the minute")
    a.plot(minutes, peak, "s--", label="peak RSS so far")
    a.plot(minutes, rest, "^-", label="RSS less the capacity of vio_run's recorder arrays")
    a.set_ylabel("MiB")
    a.set_ylim(bottom=0)
    a.legend()
    b.plot(minutes, cpu, "o-", label="processor time (pipeline thread)")
    b.plot(minutes, wall, "s--", label="wall time (machine shared)")
    b.set_ylabel("ms per frame (mean)")
    b.set_xlabel("minute of data")
    b.set_ylim(bottom=0)
    b.legend()
    fig.suptitle("vio_run soak: %s" % s["dataset"])
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    print("plot:", png_path)


if __name__ == "__main__":
    main()
