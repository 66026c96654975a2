#!/usr/bin/env python3
"""Runs one batch job, a single CLI call, and records how it ended.

    job.py --dir DIR [--strict] -- COMMAND...

Writes DIR/started when it begins, COMMAND's output to DIR/stdout.log and DIR/stderr.log, and
DIR/result.json: status (ok or failed), reason, exit code, wall time, the command. A command that
fails is a finished job with status failed (exit 0, so the engine goes on and the report shows it);
--strict exits with the command's status instead, for steps others depend on (renders). A command
ended by a signal (Ctrl-C, a killed batch) did not finish: no result, so the engine reruns it.
"""

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

# glog's error line: "E20261217 09:41:02.123456 1234 file.cc:12] message".
GLOG_ERROR = re.compile(r"^[EF]\d{8} [\d:.]+\s+\d+ [^\]]+\] (.*)$")


def failure_reason(stderr_path, code):
    """The last error line the command logged, else its last line, else its exit status."""
    try:
        with open(stderr_path, encoding="utf-8", errors="replace") as f:
            lines = [line.rstrip() for line in f if line.strip()]
    except OSError:
        lines = []
    errors = [m.group(1) for m in map(GLOG_ERROR.match, lines) if m]
    if errors:
        return errors[-1]
    return lines[-1] if lines else f"exit status {code}"


def write_json_atomically(path, value):
    with open(path + ".partial", "w", encoding="utf-8") as f:
        json.dump(value, f, indent=1, sort_keys=True)
    os.replace(path + ".partial", path)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dir", required=True)
    parser.add_argument("--strict", action="store_true")
    parser.add_argument("command", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("no command")
    os.makedirs(args.dir, exist_ok=True)
    result_path = os.path.join(args.dir, "result.json")
    for stale in (result_path, os.path.join(args.dir, "out")):
        if os.path.isdir(stale):
            shutil.rmtree(stale)
        elif os.path.exists(stale):
            os.remove(stale)
    with open(os.path.join(args.dir, "started"), "w", encoding="utf-8") as f:
        f.write(f"{time.time():.3f}\n")
    stderr_path = os.path.join(args.dir, "stderr.log")
    start = time.monotonic()
    with open(os.path.join(args.dir, "stdout.log"), "wb") as out, open(stderr_path, "wb") as err:
        try:
            code = subprocess.call(command, stdout=out, stderr=err)
        except OSError as error:
            err.write(f"cannot start {command[0]}: {error.strerror}\n".encode())
            code = 127
    wall_s = time.monotonic() - start
    if code < 0:
        print(f"job.py: {command[0]} ended by {signal.Signals(-code).name}; not finished", file=sys.stderr)
        return 128 - code
    result = {"status": "ok" if code == 0 else "failed", "reason": "" if code == 0 else failure_reason(stderr_path, code),
              "exit_code": code, "wall_s": wall_s, "command": command}
    write_json_atomically(result_path, result)
    return code if args.strict else 0


if __name__ == "__main__":
    sys.exit(main())
