"""vio_batch: runs a batch spec (configs/batch/default.yaml documents it) on Snakemake and writes
its report. Started by tools/batch/vio_batch, which picks the project's Python venv.

    tools/batch/vio_batch SPEC.yaml --out DIR [--cores N] [--profile slurm] [--build DIR] [--dry_run]

Local by default (Snakemake's own scheduler, --cores jobs at once); --profile NAME uses
tools/batch/profiles/NAME (or a profile folder path), e.g. slurm. Rerunning the same command
resumes: finished jobs are kept, unfinished ones are run. Exit status: 0 when every job is ok,
1 when some failed (the report shows which and why), 2 for a bad spec or command line.
"""

import argparse
import fcntl
import json
import os
import signal
import subprocess
import sys
import time

import report
import spec as batch_spec

HERE = os.path.dirname(os.path.abspath(__file__))
SNAKEFILE = os.path.join(HERE, "Snakefile")
POLL_S = 1.0
QUIET_PRINT_EVERY_S = 15.0


def parse_args():
    parser = argparse.ArgumentParser(prog="vio_batch", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("spec", help="batch spec (YAML)")
    parser.add_argument("--out", required=True, help="output folder (created; rerun with the same one to resume)")
    parser.add_argument("--cores", type=int, default=os.cpu_count(), help="jobs at once, locally (default: all cores)")
    parser.add_argument("--profile", default="", help="Snakemake profile: a name in tools/batch/profiles or a folder")
    parser.add_argument("--build", default=os.path.join(batch_spec.REPO, "build"), help="build folder of the project")
    parser.add_argument("--dry_run", action="store_true", help="show what would run, run nothing")
    args = parser.parse_args()
    if args.cores < 1:
        parser.error("--cores must be >= 1")
    return args


def profile_folder(name):
    if not name:
        return ""
    folder = name if os.path.isdir(name) else os.path.join(HERE, "profiles", name)
    if not os.path.isfile(os.path.join(folder, "config.yaml")):
        known = sorted(os.listdir(os.path.join(HERE, "profiles")))
        sys.exit(f"vio_batch: no profile '{name}' (a folder with config.yaml; known: {', '.join(known)})")
    return os.path.abspath(folder)


def check_tools(plan):
    commands = [r["command"] for r in plan["renders"]] + [j["command"] for j in plan["jobs"]]
    for tool in sorted({c.split(" ", 1)[0] for c in commands}):
        if not os.access(tool, os.X_OK):
            sys.exit(f"vio_batch: {tool} is missing; build the project first (scripts/build.sh) or pass --build")


class Progress:
    """Counts renders and jobs as done, running or failed from the files job.py writes."""

    def __init__(self, plan, out):
        self.items = [os.path.join(out, "renders", r["id"]) for r in plan["renders"]] + \
                     [os.path.join(out, "jobs", j["id"]) for j in plan["jobs"]]
        self.since = time.time()
        self.tty = sys.stderr.isatty()
        self.last_line = ""
        self.last_print = 0.0

    @staticmethod
    def _mtime(path):
        try:
            return os.stat(path).st_mtime
        except OSError:
            return None

    def counts(self):
        done = failed = running = finished_now = 0
        for d in self.items:
            result_t = self._mtime(os.path.join(d, "result.json"))
            started_t = self._mtime(os.path.join(d, "started"))
            if result_t is not None and (started_t is None or result_t >= started_t):
                status = (report.read_json(os.path.join(d, "result.json")) or {}).get("status")
                done += status == "ok"
                failed += status != "ok"
                finished_now += result_t >= self.since
            elif started_t is not None and started_t >= self.since:
                running += 1
        return done, running, failed, finished_now

    def line(self):
        done, running, failed, finished_now = self.counts()
        total = len(self.items)
        elapsed = time.time() - self.since
        remaining = total - done - failed
        eta = "-"
        if finished_now and remaining:
            seconds = remaining * elapsed / finished_now
            eta = f"{int(seconds // 60)}m{int(seconds % 60):02d}s"
        return (f"{done + failed}/{total} finished: {done} done, {failed} failed, {running} running, "
                f"{remaining - running} waiting; elapsed {int(elapsed // 60)}m{int(elapsed % 60):02d}s, ETA {eta}")

    def show(self, final=False):
        text = self.line()
        now = time.time()
        if self.tty:
            sys.stderr.write("\r" + text.ljust(len(self.last_line)) + ("\n" if final else ""))
            sys.stderr.flush()
        elif final or (text.split(";")[0] != self.last_line.split(";")[0]) or \
                now - self.last_print >= QUIET_PRINT_EVERY_S:
            print(text, file=sys.stderr, flush=True)
            self.last_print = now
        self.last_line = text


def snakemake_command(args, out, plan_path):
    command = [sys.executable, "-m", "snakemake", "--snakefile", SNAKEFILE, "--directory", out,
               "--config", f"plan={plan_path}", "--keep-going", "--rerun-incomplete",
               # vio_batch holds its own lock on the folder, so a lock left by a killed run never blocks.
               "--nolock"]
    profile = profile_folder(args.profile)
    command += ["--profile", profile] if profile else ["--cores", str(args.cores)]
    if args.dry_run:
        command += ["--dry-run", "--quiet", "rules"]
    return command


def run_engine(command, out):
    """Runs Snakemake with its output in logs/snakemake.log, showing progress; returns its status."""
    os.makedirs(os.path.join(out, "logs"), exist_ok=True)
    log_path = os.path.join(out, "logs", "snakemake.log")
    with open(os.path.join(out, "plan.json"), encoding="utf-8") as f:
        progress = Progress(json.load(f), out)
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    with open(log_path, "a", encoding="utf-8") as log:
        log.write(f"\n==== {time.strftime('%Y-%m-%d %H:%M:%S')} {' '.join(command)}\n")
        log.flush()
        engine = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env)
        try:
            while engine.poll() is None:
                progress.show()
                time.sleep(POLL_S)
        except KeyboardInterrupt:
            engine.send_signal(signal.SIGINT)
            engine.wait()
            progress.show(final=True)
            print(f"vio_batch: interrupted; rerun the same command to resume (engine log: {log_path})",
                  file=sys.stderr)
            sys.exit(130)
    progress.show(final=True)
    return engine.returncode, log_path


def main():
    args = parse_args()
    try:
        spec = batch_spec.load_spec(args.spec)
    except batch_spec.SpecError as error:
        print(f"vio_batch: {error}", file=sys.stderr)
        return 2
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    lock = open(os.path.join(out, ".vio_batch.lock"), "w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        print(f"vio_batch: another vio_batch is running on {out}", file=sys.stderr)
        return 2
    plan = batch_spec.make_plan(spec, out, os.path.abspath(args.build))
    check_tools(plan)
    plan_path = os.path.join(out, "plan.json")
    with open(plan_path, "w", encoding="utf-8") as f:
        json.dump(plan, f, indent=1)
    print(f"vio_batch: {len(plan['renders'])} renders and {len(plan['jobs'])} jobs "
          f"({len(spec.datasets)} datasets, {len(spec.shifts_ms)} shifts, {spec.repeats} repeats, modes "
          f"{'+'.join(spec.modes)}) into {out}", file=sys.stderr)
    command = snakemake_command(args, out, plan_path)
    if args.dry_run:
        return subprocess.call(command)
    code, log_path = run_engine(command, out)
    rows = report.write_report(out)
    failed = [r for r in rows if r["status"] == "failed"]
    for r in failed:
        print(f"  failed: {r['job']}: {r['reason']}", file=sys.stderr)
    if code != 0 and not failed:
        print(f"vio_batch: the engine failed (see {log_path})", file=sys.stderr)
        return 1
    print(f"vio_batch: {len(rows) - len(failed)} of {len(rows)} jobs ok; report {os.path.join(out, 'report.html')}, "
          f"table {os.path.join(out, 'runs.csv')}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
