"""A batch's report: runs.csv (one row per job), aggregate tables (CSV, JSON, Markdown), plots (PNG
and SVG) and one self-contained report.html, all from the jobs' own output files (vio_run's
summary.json and calibration.csv, vio_init_bench's runs.csv and summary.json).

    python3 tools/batch/report.py OUT     # (re)writes the report of a batch folder

Everything written depends only on the jobs' outputs, in the plan's order, so a resumed batch
gives the same files as an uninterrupted one, apart from the wall-clock columns (wall_s,
x_real_time).
"""

import base64
import csv
import html
import json
import math
import os
import statistics
import sys

import numpy as np

TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [os.path.join(TOOLS, "eval"), os.path.join(TOOLS, "init_bench")]
import bench_table  # noqa: E402  (tools/init_bench: vio_init_bench's failures by reason)
import plot_trajectory  # noqa: E402  (tools/eval: reads trajectories, draws the top view)

# Two-sided 95 % normal quantile for the Wilson score interval.
Z95 = 1.959963984540054

COMMON_COLUMNS = ["job", "dataset", "seed", "mode", "backend", "config", "shift_ms", "repeat", "applied_shift_ms",
                  "status", "reason", "wall_s", "log"]
RUN_COLUMNS = ["initialized", "init_data_s", "resets", "segments", "ate_rmse_m", "ate_rot_rmse_deg", "rpe_length_m",
               "rpe_trans_rmse_m", "td_err_ms", "rot_err_deg", "trans_err_m", "td_within_1ms_after_s",
               "x_real_time"]
INIT_COLUMNS = ["init_runs", "init_successes", "init_success_rate", "time_to_init_s_median", "init_rot_err_deg",
                "init_trans_err_m", "init_td_err_ms", "init_scale_err_pct"]
# Columns that measure the machine, not the estimate: they differ between two runs of one job.
WALL_CLOCK_COLUMNS = ("wall_s", "x_real_time")


def _get(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or d.get(k) is None:
            return None
        d = d[k]
    return d


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def _unfinished_reason(out, job_dir):
    """Why a job has no result: the engine did not run it to its end (killed, or never started)."""
    try:
        with open(os.path.join(out, job_dir, "stderr.log"), encoding="utf-8", errors="replace") as f:
            lines = [line.strip() for line in f if line.strip()]
    except OSError:
        return "not run (see logs/snakemake.log)"
    return "did not finish" + (f"; last log line: {lines[-1]}" if lines else "") + " (see logs/snakemake.log)"


def _run_figures(out_dir):
    s = read_json(os.path.join(out_dir, "summary.json"))
    if s is None:
        return {}, "no summary.json"
    ev = s.get("evaluation") or {}
    rpe = sorted(ev.get("rpe") or [], key=lambda e: e["length_m"])
    f = {"initialized": _get(s, "init", "initialized"), "init_data_s": _get(s, "init", "data_time_s"),
         "resets": s.get("resets"), "segments": s.get("segments"), "ate_rmse_m": ev.get("ate_rmse_m"),
         "ate_rot_rmse_deg": ev.get("ate_rot_rmse_deg"),
         "rpe_length_m": rpe[0]["length_m"] if rpe else None,
         "rpe_trans_rmse_m": rpe[0].get("trans_rmse_m") if rpe else None,
         "td_err_ms": _get(s, "calibration_error", "td_ms"), "rot_err_deg": _get(s, "calibration_error", "rotation_deg"),
         "trans_err_m": _get(s, "calibration_error", "translation_m"),
         "td_within_1ms_after_s": _get(s, "calibration_error", "td_within_1ms_after_s"),
         "x_real_time": _get(s, "speed", "x_real_time")}
    reason = ""
    if not f["initialized"]:
        reason = "not initialized: {} ({})".format(_get(s, "init", "last_reason"), _get(s, "init", "last_message"))
    elif ev.get("error"):
        reason = "evaluation: " + ev["error"]
    return f, reason


def _init_runs(out_dir):
    """vio_init_bench's per-start rows of one job."""
    try:
        with open(os.path.join(out_dir, "runs.csv"), encoding="utf-8") as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def _finite_median(values):
    values = [v for v in values if v is not None and math.isfinite(v)]
    return statistics.median(values) if values else None


def _float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def _init_figures(out_dir):
    rows = _init_runs(out_dir)
    if not rows:
        return {}, "no runs.csv"
    ok = [r for r in rows if r["success"] == "1"]
    f = {"init_runs": len(rows), "init_successes": len(ok), "init_success_rate": len(ok) / len(rows),
         "time_to_init_s_median": _finite_median([_float(r["data_s"]) for r in ok])}
    for column, source in (("init_rot_err_deg", "rot_err_deg"), ("init_trans_err_m", "trans_err_m"),
                           ("init_td_err_ms", "td_err_ms"), ("init_scale_err_pct", "scale_err_pct")):
        f[column] = _finite_median([_float(r[source]) for r in ok])
    return f, ""


def collect_rows(plan, out):
    """One row per job of the plan, in its order; a job without result.json is failed."""
    rows = []
    for job in plan["jobs"]:
        job_dir = os.path.join("jobs", job["id"])
        row = dict.fromkeys(COMMON_COLUMNS + RUN_COLUMNS + INIT_COLUMNS)
        row.update(job=job["id"], dataset=job["dataset"], seed=job["seed"], mode=job["mode"], backend=job["backend"],
                   config=job["config"], shift_ms=job["shift_ms"], repeat=job["repeat"],
                   applied_shift_ms=job["applied_shift_ms"], log=os.path.join(job_dir, "stderr.log"))
        result = read_json(os.path.join(out, job_dir, "result.json"))
        if result is None:
            render = next((r for r in plan["renders"] if r["id"] == job["render"]), None)
            render_result = read_json(os.path.join(out, "renders", render["id"], "result.json")) if render else None
            if render_result is not None and render_result["status"] == "failed":
                reason = "render {} failed: {}".format(render["id"], render_result["reason"])
            else:
                reason = _unfinished_reason(out, job_dir)
            row.update(status="failed", reason=reason)
            rows.append(row)
            continue
        row.update(status=result["status"], reason=result["reason"], wall_s=result["wall_s"])
        if result["status"] == "ok":
            figures, note = (_run_figures if job["mode"] == "run" else _init_figures)(os.path.join(out, job_dir, "out"))
            row.update(figures)
            if note.startswith("no "):
                row.update(status="failed", reason=note)
            else:
                row["reason"] = note
        rows.append(row)
    return rows


def wilson_interval(successes, n):
    """95 % Wilson score interval of a binomial proportion; (nan, nan) for n = 0."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    denominator = 1.0 + Z95 ** 2 / n
    center = (p + Z95 ** 2 / (2 * n)) / denominator
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95 ** 2 / (4 * n * n)) / denominator
    return max(0.0, center - half), min(1.0, center + half)


def _values(rows, key):
    return [r[key] for r in rows if r[key] is not None and math.isfinite(r[key])]


def _mean(values):
    return statistics.mean(values) if values else None


def _groups(rows, keys):
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    return groups


def run_table(rows):
    """Per (dataset, backend, config, shift): ATE over seeds and repeats, RPE, calibration, init, speed."""
    table = []
    for (dataset, backend, config, shift), group in _groups([r for r in rows if r["mode"] == "run"],
                                                             ("dataset", "backend", "config", "shift_ms")).items():
        ok = [r for r in group if r["status"] == "ok"]
        ate = _values(ok, "ate_rmse_m")
        table.append({
            "dataset": dataset, "backend": backend, "config": config, "shift_ms": shift, "jobs": len(group),
            "failed": len(group) - len(ok), "initialized": sum(1 for r in ok if r["initialized"]),
            "ate_mean_m": _mean(ate), "ate_std_m": statistics.stdev(ate) if len(ate) > 1 else None,
            "ate_min_m": min(ate) if ate else None, "ate_max_m": max(ate) if ate else None,
            "rpe_trans_mean_m": _mean(_values(ok, "rpe_trans_rmse_m")),
            "td_abs_err_mean_ms": _mean([abs(v) for v in _values(ok, "td_err_ms")]),
            "rot_err_mean_deg": _mean(_values(ok, "rot_err_deg")),
            "trans_err_mean_m": _mean(_values(ok, "trans_err_m")),
            "time_to_init_mean_s": _mean(_values(ok, "init_data_s")),
            "resets_mean": _mean(_values(ok, "resets")),
            "x_real_time_mean": _mean(_values(ok, "x_real_time"))})
    return table


def init_table(rows, out):
    """Per (dataset, config, shift): initializer success over every start, seed and repeat with its
    95 % CI, and the medians over the successful starts (vio_init_bench's runs.csv rows, pooled)."""
    table = []
    for (dataset, config, shift), group in _groups([r for r in rows if r["mode"] == "init"],
                                                    ("dataset", "config", "shift_ms")).items():
        ok = [r for r in group if r["status"] == "ok"]
        starts = [s for r in ok for s in _init_runs(os.path.join(out, "jobs", r["job"], "out"))]
        won = [s for s in starts if s["success"] == "1"]
        low, high = wilson_interval(len(won), len(starts))
        entry = {"dataset": dataset, "config": config, "shift_ms": shift, "jobs": len(group),
                 "failed": len(group) - len(ok), "runs": len(starts), "successes": len(won),
                 "success_rate": len(won) / len(starts) if starts else None,
                 "ci95_low": None if math.isnan(low) else low, "ci95_high": None if math.isnan(high) else high}
        for column, source in INIT_MEDIANS:
            entry[column] = _finite_median([_float(s[source]) for s in won])
        entry["failures"] = ", ".join(f"{k}: {v}" for k, v in sorted(bench_table.failures_by_reason(starts).items()))
        table.append(entry)
    return table


def failed_table(rows):
    return [{k: r[k] for k in ("job", "dataset", "mode", "shift_ms", "repeat", "reason", "log")}
            for r in rows if r["status"] == "failed"]


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def write_table(rows, columns, stem):
    """stem.csv, stem.json and stem.md of one table."""
    with open(stem + ".csv", "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([_cell(r[c]) for c in columns])
    with open(stem + ".json", "w", encoding="utf-8") as f:
        json.dump([{c: r[c] for c in columns} for r in rows], f, indent=1)
    with open(stem + ".md", "w", encoding="utf-8") as f:
        f.write(markdown(rows, columns))


def markdown(rows, columns):
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        lines.append("| " + " | ".join(_cell(r[c]).replace("|", "\\|") for c in columns) + " |")
    return "\n".join(lines) + "\n"


# ---- plots ----

def _short(label):
    """A dataset or config as plots name it: the folder or file name without the path."""
    return os.path.splitext(os.path.basename(os.path.normpath(label)))[0] if "/" in label else label


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "vio_batch"  # fixed ids: the same data gives the same SVG
    import matplotlib.pyplot as plt
    return plt


def _finish(plt, figure, stem):
    """Lays out, writes stem.png and stem.svg (no date or version inside: same data, same files), closes."""
    figure.tight_layout()
    figure.savefig(stem + ".png", dpi=90, metadata={"Software": None})
    figure.savefig(stem + ".svg", metadata={"Date": None})
    plt.close(figure)


def plot_ate_vs_shift(plt, rows, table, stem):
    datasets = sorted({r["dataset"] for r in table if r["ate_mean_m"] is not None})
    figure, axes = plt.subplots(1, len(datasets), figsize=(max(6.5, 5.5 * len(datasets)), 4), squeeze=False)
    for ax, dataset in zip(axes[0], datasets):
        for key, group in _groups([t for t in table if t["dataset"] == dataset], ("backend", "config")).items():
            group = [g for g in group if g["ate_mean_m"] is not None]
            if not group:
                continue
            x = [g["shift_ms"] for g in group]
            ax.errorbar(x, [g["ate_mean_m"] for g in group], yerr=[g["ate_std_m"] or 0.0 for g in group],
                        marker="o", capsize=3, label="{} / {} (mean, std)".format(key[0], _short(key[1])))
            single = [r for r in rows if r["mode"] == "run" and r["dataset"] == dataset and r["backend"] == key[0]
                      and r["config"] == key[1] and r["ate_rmse_m"] is not None]
            ax.plot([r["shift_ms"] for r in single], [r["ate_rmse_m"] for r in single], ".", color="gray",
                    alpha=0.6)
        ax.set_xlabel("camera-stamp shift [ms] (true td changes by minus this)")
        ax.set_ylabel("ATE RMSE [m] (SE(3) aligned)")
        ax.set_title(_short(dataset))
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
    figure.suptitle("ATE vs camera-stamp shift (gray: single runs)")
    _finish(plt, figure, stem)


def _rotation_angle_deg(q_xyzw, truth_xyzw):
    dot = np.abs(q_xyzw @ np.asarray(truth_xyzw))
    return np.degrees(2.0 * np.arccos(np.clip(dot, 0.0, 1.0)))


def read_calibration_rows(path, camera):
    """vio_run's calibration.csv rows of one camera (e.g. "cam0") as (t s, [td_ms, qx, qy, qz, qw, px, py, pz])
    arrays. Columns: t, segment, camera, td_ms, qx, qy, qz, qw, px, py, pz, intrinsics."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#")) if r and r[2] == camera]
    t = np.array([float(r[0]) for r in rows])
    values = np.array([[float(v) for v in r[3:11]] for r in rows]).reshape(-1, 8)
    return t, values


def _calibration_series(out_dir):
    """(time since initialization s, td error ms, rotation error deg, translation error cm) of one run's base
    camera (the first of summary.json's `cameras`; the truth is that camera's)."""
    s = read_json(os.path.join(out_dir, "summary.json"))
    path = os.path.join(out_dir, "calibration.csv")
    if s is None or not os.path.exists(path):
        return None
    t, data = read_calibration_rows(path, (s.get("cameras") or ["cam0"])[0])
    if t.size == 0:
        return None
    truth = s["truth"]
    td = data[:, 0] - truth["td_ms"]
    rot = _rotation_angle_deg(data[:, 1:5], truth["q_b_c_xyzw"])
    trans = 100.0 * np.linalg.norm(data[:, 5:8] - np.asarray(truth["p_b_c_m"]), axis=1)
    return t - t[0], td, rot, trans


def plot_calibration(plt, rows, out, stem):
    run_rows = [r for r in rows if r["mode"] == "run" and r["status"] == "ok"]
    datasets = sorted({r["dataset"] for r in run_rows})
    shifts = sorted({r["shift_ms"] for r in run_rows})
    colors = plt.get_cmap("coolwarm")
    figure, axes = plt.subplots(len(datasets), 3, figsize=(15, 3.6 * len(datasets)), squeeze=False)
    for row_axes, dataset in zip(axes, datasets):
        labelled = set()
        for r in [r for r in run_rows if r["dataset"] == dataset]:
            series = _calibration_series(os.path.join(out, "jobs", r["job"], "out"))
            if series is None:
                continue
            color = colors(shifts.index(r["shift_ms"]) / max(1, len(shifts) - 1))
            label = None if r["shift_ms"] in labelled else f"{r['shift_ms']:+g} ms"
            labelled.add(r["shift_ms"])
            for ax, values in zip(row_axes, series[1:]):
                ax.plot(series[0], values, color=color, lw=0.8, alpha=0.8, label=label)
        for ax, name in zip(row_axes, ("td error [ms]", "extrinsic rotation error [deg]",
                                       "extrinsic translation error [cm]")):
            ax.set_xlabel("time since initialization [s]")
            ax.set_ylabel(name)
            ax.set_title(_short(dataset))
            ax.grid(alpha=0.3)
        row_axes[1].set_yscale("log")
        row_axes[2].set_yscale("log")
        row_axes[0].legend(title="shift", fontsize="x-small", ncol=2)
    figure.suptitle("Online calibration over time (every run; color: camera-stamp shift)")
    _finish(plt, figure, stem)


def plot_init_success(plt, table, stem):
    figure, ax = plt.subplots(figsize=(7, 4))
    for key, group in _groups(table, ("dataset", "config")).items():
        group = [g for g in group if g["success_rate"] is not None]
        x = np.array([g["shift_ms"] for g in group])
        rate = np.array([g["success_rate"] for g in group])
        err = np.array([[g["success_rate"] - g["ci95_low"] for g in group],
                        [g["ci95_high"] - g["success_rate"] for g in group]])
        if len(group):
            ax.errorbar(x, 100 * rate, yerr=100 * err, marker="o", capsize=3,
                        label="{} / {}".format(_short(key[0]), _short(key[1])))
    ax.set_xlabel("camera-stamp shift [ms]")
    ax.set_ylabel("initializer success [%] (95 % Wilson CI)")
    ax.set_ylim(-5, 105)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title("Initialization success rate vs shift")
    _finish(plt, figure, stem)


def plot_time_to_init(plt, rows, out, stem):
    """Distribution per shift of the data time the initializer needed (successful starts)."""
    init_rows = [r for r in rows if r["mode"] == "init" and r["status"] == "ok"]
    datasets = sorted({r["dataset"] for r in init_rows})
    figure, axes = plt.subplots(1, len(datasets), figsize=(max(6.5, 5.5 * len(datasets)), 4), squeeze=False)
    for ax, dataset in zip(axes[0], datasets):
        by_shift = {}
        for r in [r for r in init_rows if r["dataset"] == dataset]:
            times = [_float(x["data_s"]) for x in _init_runs(os.path.join(out, "jobs", r["job"], "out"))
                     if x["success"] == "1"]
            by_shift.setdefault(r["shift_ms"], []).extend(t for t in times if t is not None)
        shifts = sorted(by_shift)
        ax.boxplot([by_shift[s] or [np.nan] for s in shifts], positions=range(len(shifts)))
        ax.set_xticks(range(len(shifts)), [f"{s:+g}" for s in shifts])
        ax.set_xlabel("camera-stamp shift [ms]")
        ax.set_ylabel("time to init [s of data] (successful starts)")
        ax.set_title(_short(dataset))
        ax.grid(alpha=0.3)
    figure.suptitle("Time to initialize (vio_init_bench: every start, seed, repeat)")
    _finish(plt, figure, stem)


def plot_trajectories(plt, plan, rows, out, stem):
    """Top view of every run (repeat 0) against the groundtruth, one panel per shift."""
    run_rows = [r for r in rows if r["mode"] == "run" and r["repeat"] == 0]
    panels = _groups(run_rows, ("dataset", "seed", "backend", "config"))
    shifts = sorted({r["shift_ms"] for r in run_rows})
    cols = min(6, len(shifts))
    figure, axes = plt.subplots(len(panels) * math.ceil(len(shifts) / cols), cols,
                                figsize=(3.0 * cols, 3.0 * len(panels) * math.ceil(len(shifts) / cols)),
                                squeeze=False)
    dataset_dir = {j["id"]: j["dataset_dir"] for j in plan["jobs"]}
    for p, (key, group) in enumerate(panels.items()):
        for i, shift in enumerate(shifts):
            ax = axes[p * math.ceil(len(shifts) / cols) + i // cols][i % cols]
            r = next((r for r in group if r["shift_ms"] == shift), None)
            title = "{}{} {:+g} ms".format(_short(key[0]), "" if key[1] is None else f" s{key[1]}", shift)
            gt = os.path.join(dataset_dir[r["job"]], "mav0", "state_groundtruth_estimate0", "data.csv") if r else ""
            est = os.path.join(out, "jobs", r["job"], "out", "trajectory_aligned.tum") if r else ""
            if r is None or r["status"] != "ok" or not os.path.exists(gt) or not os.path.exists(est):
                ax.set_title(title + ": " + ("failed" if r and r["status"] == "failed" else "no trajectory"),
                             fontsize="small", color="red")
                ax.set_axis_off()
                continue
            plot_trajectory.draw_top_view(ax, plot_trajectory.read_positions(gt)[1],
                                          plot_trajectory.read_positions(est)[1])
            ax.set_title(title + (f", ATE {r['ate_rmse_m']:.3f} m" if r["ate_rmse_m"] is not None else ""),
                         fontsize="small")
        for i in range(len(shifts), math.ceil(len(shifts) / cols) * cols):
            axes[p * math.ceil(len(shifts) / cols) + i // cols][i % cols].set_axis_off()
    axes[0][0].legend(fontsize="x-small")
    figure.suptitle("Top view: aligned estimate (red) vs groundtruth (black), repeat 0")
    _finish(plt, figure, stem)


# ---- report ----

RUN_TABLE_COLUMNS = ["dataset", "backend", "config", "shift_ms", "jobs", "failed", "initialized", "ate_mean_m",
                     "ate_std_m", "ate_min_m", "ate_max_m", "rpe_trans_mean_m", "td_abs_err_mean_ms",
                     "rot_err_mean_deg", "trans_err_mean_m", "time_to_init_mean_s", "resets_mean",
                     "x_real_time_mean"]
# Medians over successful starts: (table column, vio_init_bench runs.csv column).
INIT_MEDIANS = [("time_to_init_median_s", "data_s"), ("rot_err_median_deg", "rot_err_deg"),
                ("trans_err_median_m", "trans_err_m"), ("td_err_median_ms", "td_err_ms"),
                ("scale_err_median_pct", "scale_err_pct"), ("gravity_err_median_deg", "gravity_err_deg"),
                ("bg_err_median_rad_s", "bg_err_rad_s"), ("ba_err_median_m_s2", "ba_err_m_s2")]
INIT_TABLE_COLUMNS = ["dataset", "config", "shift_ms", "jobs", "failed", "runs", "successes", "success_rate",
                      "ci95_low", "ci95_high"] + [c for c, _ in INIT_MEDIANS] + ["failures"]
FAILED_COLUMNS = ["job", "dataset", "mode", "shift_ms", "repeat", "reason", "log"]
ALL_COLUMNS = COMMON_COLUMNS + RUN_COLUMNS + INIT_COLUMNS
PLOTS = [("ate_vs_shift", "ATE vs shift", "run"), ("calibration_convergence", "td and extrinsic convergence", "run"),
         ("init_success_vs_shift", "Initialization success vs shift", "init"),
         ("time_to_init", "Time-to-init distribution", "init"), ("trajectories", "Trajectories, top view", "run")]


def _html_table(rows, columns, row_class=None):
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = []
    for r in rows:
        cls = f' class="{row_class(r)}"' if row_class and row_class(r) else ""
        body.append(f"<tr{cls}>" + "".join(f"<td>{html.escape(_cell(r[c]))}</td>" for c in columns) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


STYLE = """
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; font-size: 12px; margin-bottom: 1em; }
th, td { border: 1px solid #bbb; padding: 2px 6px; text-align: right; }
th { background: #eee; }
tr.failed td { background: #fdd; }
img { max-width: 100%; border: 1px solid #ddd; }
.scroll { overflow-x: auto; }
.ok { color: #070; } .bad { color: #b00; }
"""


def write_html(path, plan, rows, tables, plots, out):
    failed = [r for r in rows if r["status"] == "failed"]
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>vio_batch report</title>"
             f"<style>{STYLE}</style></head><body>",
             "<h1>vio_batch report</h1>",
             f"<p>Spec: <code>{html.escape(plan['spec'])}</code>. Jobs: {len(rows)}, "
             f"<span class='ok'>{len(rows) - len(failed)} ok</span>, "
             f"<span class='bad'>{len(failed)} failed</span>. Renders: {len(plan['renders'])}.</p>",
             "<h2 id='failed'>Failed jobs</h2>",
             _html_table(failed, FAILED_COLUMNS, lambda r: "failed") if failed else "<p>none</p>"]
    for key, title, columns in (("run_by_shift", "vio_run per dataset, backend and shift", RUN_TABLE_COLUMNS),
                                ("init_by_shift", "Initializer success per dataset and shift", INIT_TABLE_COLUMNS)):
        parts.append(f"<h2 id='{key}'>{title}</h2>")
        parts.append(f"<div class='scroll'>{_html_table(tables[key], columns)}</div>" if tables[key]
                     else "<p>no jobs of this mode</p>")
    for name, title, _ in PLOTS:
        parts.append(f"<h2 id='{name}'>{title}</h2>")
        png = os.path.join(out, "plots", name + ".png")
        if name in plots:
            with open(png, "rb") as f:
                data = base64.b64encode(f.read()).decode()
            parts.append(f"<img alt='{name}' src='data:image/png;base64,{data}'>")
        else:
            parts.append("<p>no jobs of this mode</p>")
    parts.append("<h2 id='runs'>All jobs (runs.csv)</h2>")
    parts.append(f"<div class='scroll'>{_html_table(rows, ALL_COLUMNS, lambda r: r['status'])}</div>")
    parts.append("</body></html>\n")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(parts))


def write_report(out):
    """Writes runs.csv, tables/, plots/ and report.html of the batch in folder `out`."""
    with open(os.path.join(out, "plan.json"), encoding="utf-8") as f:
        plan = json.load(f)
    rows = collect_rows(plan, out)
    write_table(rows, ALL_COLUMNS, os.path.join(out, "runs"))
    os.makedirs(os.path.join(out, "tables"), exist_ok=True)
    tables = {"run_by_shift": run_table(rows), "init_by_shift": init_table(rows, out), "failed_jobs": failed_table(rows)}
    write_table(tables["run_by_shift"], RUN_TABLE_COLUMNS, os.path.join(out, "tables", "run_by_shift"))
    write_table(tables["init_by_shift"], INIT_TABLE_COLUMNS, os.path.join(out, "tables", "init_by_shift"))
    write_table(tables["failed_jobs"], FAILED_COLUMNS, os.path.join(out, "tables", "failed_jobs"))
    plt = _pyplot()
    os.makedirs(os.path.join(out, "plots"), exist_ok=True)
    stem = lambda name: os.path.join(out, "plots", name)  # noqa: E731
    plots = set()
    if tables["run_by_shift"]:
        plot_ate_vs_shift(plt, rows, tables["run_by_shift"], stem("ate_vs_shift"))
        plot_calibration(plt, rows, out, stem("calibration_convergence"))
        plot_trajectories(plt, plan, rows, out, stem("trajectories"))
        plots |= {"ate_vs_shift", "calibration_convergence", "trajectories"}
    if tables["init_by_shift"]:
        plot_init_success(plt, tables["init_by_shift"], stem("init_success_vs_shift"))
        plot_time_to_init(plt, rows, out, stem("time_to_init"))
        plots |= {"init_success_vs_shift", "time_to_init"}
    write_html(os.path.join(out, "report.html"), plan, rows, tables, plots, out)
    return rows


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    write_report(sys.argv[1])
