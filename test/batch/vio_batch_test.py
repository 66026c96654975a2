"""End to end test of tools/batch/vio_batch on the local engine.

    vio_batch_test.py VIO_BATCH BUILD_DIR SCENARIO CONFIG

1. Malformed specs (an unknown top-level key, an unknown dataset key) give exit status 2 and a
   message naming the file, line and key, before anything runs.
2. A tiny spec (one rendered 12 s Huang circle, seed 1, shifts 0 and +30 ms, modes run and init)
   plus a corrupt EuRoC folder runs end to end with 2 cores: the corrupt dataset's jobs are failed
   with a reason, the others ok with their figures; report.html has every table and plot embedded;
   every table is written as CSV, JSON and Markdown and every plot as PNG and SVG; headless
   Chromium renders the report to a screenshot that is not blank.
3. Resume: with one finished job's result removed, the same command reruns that job only (the
   render and every other job keep their files) and gives the same runs.csv apart from the
   wall-clock columns.
"""

import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

VIO_BATCH, BUILD, SCENARIO, CONFIG = sys.argv[1:5]
TABLES = ("run_by_shift", "init_by_shift", "failed_jobs")
PLOTS = ("ate_vs_shift", "calibration_convergence", "init_success_vs_shift", "time_to_init", "trajectories")
WALL_CLOCK = ("wall_s", "x_real_time")


def batch(spec, out):
    return subprocess.run([VIO_BATCH, spec, "--out", out, "--cores", "2", "--build", BUILD],
                          capture_output=True, text=True)


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def malformed_specs(work):
    cases = {
        "top": ("datasets:\n  - scenario: {}\nshift_ms: [0, 10]\n".format(SCENARIO), ":3: unknown key 'shift_ms'"),
        "dataset": ("datasets:\n  - scenario: {}\n    seed: 2\n".format(SCENARIO), ":3: unknown key 'seed' in datasets[0]"),
        "value": ("datasets:\n  - scenario: {}\nmodes: [run, fly]\n".format(SCENARIO), "unknown value 'fly'"),
    }
    for name, (text, expected) in cases.items():
        path = os.path.join(work, f"bad_{name}.yaml")
        write(path, text)
        r = batch(path, os.path.join(work, f"out_bad_{name}"))
        check(r.returncode == 2, f"{name}: exit status {r.returncode}, want 2; stderr: {r.stderr}")
        check(expected in r.stderr and path in r.stderr, f"{name}: message lacks '{expected}': {r.stderr}")
        check(not os.path.exists(os.path.join(work, f"out_bad_{name}", "plan.json")), f"{name}: something ran")
        print(f"malformed spec ({name}): {r.stderr.strip()}")


def corrupt_dataset(work):
    root = os.path.join(work, "corrupt")
    for sensor in ("cam0/data", "imu0"):
        os.makedirs(os.path.join(root, "mav0", sensor))
    write(os.path.join(root, "mav0", "imu0", "data.csv"), "#timestamp,w_x\nthis is not a number,1\n")
    write(os.path.join(root, "mav0", "cam0", "data.csv"), "#timestamp [ns],filename\n")
    return root


def read_rows(out):
    with open(os.path.join(out, "runs.csv"), encoding="utf-8") as f:
        return list(csv.DictReader(f))


def check_report(out, rows):
    check(len(rows) == 8, f"{len(rows)} rows in runs.csv, want 8 (2 datasets x 2 shifts x 2 modes)")
    for r in rows:
        for column in ("dataset", "shift_ms", "mode", "repeat", "status", "reason"):
            check(column in r, f"runs.csv has no column {column}")
        if r["dataset"].endswith("corrupt"):
            check(r["status"] == "failed" and "data.csv" in r["reason"], f"corrupt job not failed with a reason: {r}")
        else:
            check(r["status"] == "ok", f"job failed: {r}")
            if r["mode"] == "run":
                check(r["initialized"] == "yes" and float(r["ate_rmse_m"]) > 0.0, f"run has no ATE: {r}")
            else:
                check(int(r["init_runs"]) > 0 and r["init_success_rate"] != "", f"init job has no runs: {r}")
    for name in TABLES:
        for ext in ("csv", "json", "md"):
            check(os.path.getsize(os.path.join(out, "tables", f"{name}.{ext}")) > 0, f"missing table {name}.{ext}")
    with open(os.path.join(out, "tables", "failed_jobs.json"), encoding="utf-8") as f:
        check(len(json.load(f)) == 4, "failed_jobs.json must list the 4 corrupt jobs")
    for name in PLOTS:
        for ext in ("png", "svg"):
            check(os.path.getsize(os.path.join(out, "plots", f"{name}.{ext}")) > 1000, f"missing plot {name}.{ext}")
    with open(os.path.join(out, "report.html"), encoding="utf-8") as f:
        page = f.read()
    for name in ("failed", "run_by_shift", "init_by_shift", "runs") + PLOTS:
        check(f"id='{name}'" in page, f"report.html has no section {name}")
    check(page.count("src='data:image/png;base64,") == len(PLOTS), "report.html must embed every plot")
    check("src='http" not in page and "href='http" not in page, "report.html must be self-contained")
    check(page.count("<tr class=\"failed\">") >= 8, "failed jobs must be marked in the tables")


def check_screenshot(out):
    shot = os.path.join(out, "screenshot.png")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    check(chromium is not None, "chromium is not installed (scripts/install_batch_deps.sh installs it)")
    subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    "--window-size=1400,2400", f"--screenshot={shot}", "file://" + os.path.join(out, "report.html")],
                   capture_output=True, timeout=120, check=True)
    import matplotlib.image
    pixels = matplotlib.image.imread(shot)[:, :, :3].reshape(-1, 3)
    dark = (pixels.sum(axis=1) < 1.5).mean()
    colors = len({tuple(p) for p in (pixels[::37] * 255).astype(int)})
    print(f"screenshot {shot}: {pixels.shape[0]} pixels, {100 * dark:.1f} % dark, {colors} colours sampled")
    check(0.005 < dark < 0.5 and colors > 30, "the screenshot looks blank")


def check_resume(spec, out, rows):
    results = {}
    for root, _, files in os.walk(os.path.join(out, "jobs")):
        if "result.json" in files:
            results[os.path.join(root, "result.json")] = os.stat(os.path.join(root, "result.json")).st_mtime_ns
    render = os.path.join(out, "renders", "circle_s1", "result.json")
    render_mtime = os.stat(render).st_mtime_ns
    redo = os.path.join(out, "jobs", "init", "euroc_mono", "circle_s1", "+30ms_r0", "result.json")
    os.remove(redo)
    r = batch(spec, out)
    check(r.returncode == 1, f"rerun: exit status {r.returncode}, want 1; stderr: {r.stderr}")
    check(os.path.exists(redo), "the removed job was not rerun")
    for path, mtime in results.items():
        if path != redo:
            check(os.stat(path).st_mtime_ns == mtime, f"{path} was recomputed")
    check(os.stat(render).st_mtime_ns == render_mtime, "the render was recomputed")
    strip = lambda rs: [{k: v for k, v in row.items() if k not in WALL_CLOCK} for row in rs]  # noqa: E731
    check(strip(read_rows(out)) == strip(rows), "runs.csv differs after the resumed run")
    print("resume: 1 job rerun, the others and the render kept, runs.csv equal")


def main():
    work = tempfile.mkdtemp(prefix="vio_batch_test.")
    try:
        malformed_specs(work)
        spec = os.path.join(work, "tiny.yaml")
        write(spec, f"""datasets:
  - scenario: {SCENARIO}
    name: circle
    duration_s: 12
    td_ms: 20
    seeds: [1]
  - path: {corrupt_dataset(work)}
shifts_ms: [0, 30]
modes: [run, init]
configs: [{CONFIG}]
init: {{start_every_s: 3, window_s: 6}}
""")
        out = os.path.join(work, "out")
        r = batch(spec, out)
        print(r.stderr[-3000:])
        check(r.returncode == 1, f"exit status {r.returncode}, want 1 (some jobs failed)")
        check("4 failed" in r.stderr and "ETA" in r.stderr, "no progress line with done/failed/ETA")
        rows = read_rows(out)
        check_report(out, rows)
        check_screenshot(out)
        check_resume(spec, out, rows)
    finally:
        if os.environ.get("VIO_BATCH_TEST_KEEP"):
            print("kept", work)
        else:
            shutil.rmtree(work, ignore_errors=True)
    print("vio_batch end to end: all checks passed")


if __name__ == "__main__":
    main()
