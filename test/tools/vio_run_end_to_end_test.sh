#!/usr/bin/env bash
# vio_run_end_to_end_test.sh VIO_SIM VIO_RUN SCENARIO CONFIG PYTHON3
#
# Renders 14 s of Huang et al.'s circle (true td = +30 ms), runs vio_run with no prior on the
# extrinsics or the time offset and with the stamps shifted by +10 ms on the fly (true td then
# +20 ms), and checks that every output file is there, that summary.json holds its fields, and
# that the pipeline initialized and tracked within the tolerances below.
set -euo pipefail
sim=$1 run=$2 scenario=$3 config=$4 python=$5
work=$(mktemp -d "${TMPDIR:-/tmp}/vio_run_e2e.XXXXXX")
trap 'rm -rf "$work"' EXIT

"$sim" --scenario "$scenario" --out "$work/sequence" --duration_s 14 --td_ms 30 --logtostderr=1 \
  2> "$work/sim.log" || { tail -n 20 "$work/sim.log"; exit 1; }
"$run" --dataset "$work/sequence" --out "$work/run" --config "$config" --time_shift_ms 10 \
  > "$work/run.out" 2> "$work/run.log" || { tail -n 40 "$work/run.log"; exit 1; }
grep -v "dropped" "$work/run.log" | tail -n 15

"$python" - "$work/run" <<'PY'
import json, math, os, sys

out = sys.argv[1]
for name in ["trajectory.tum", "trajectory.csv", "calibration.csv", "timing.csv", "summary.json"]:
    assert os.path.getsize(os.path.join(out, name)) > 0, name + " is missing or empty"
s = json.load(open(os.path.join(out, "summary.json")))
for key in ["dataset", "frames", "init", "initializations", "resets", "speed", "memory", "truth", "final",
            "calibration_error", "evaluation"]:
    assert key in s, "summary.json has no " + key
assert s["memory"]["peak_rss_mb"] > 0.0, s["memory"]
assert s["speed"]["pipeline_s"] > 0.0 and s["speed"]["image_read_ms_mean"] > 0.0, s["speed"]
assert s["truth"]["source"] == "sim_truth", s["truth"]
assert abs(s["truth"]["td_ms"] - 20.0) < 1e-6, "the applied shift must move the true td to +20 ms"
assert s["init"]["initialized"], "never initialized: %s" % s["init"]
assert s["frames_tracked"] > 100, s["frames_tracked"]
err, ev = s["calibration_error"], s["evaluation"]
print("ATE %.4f m, td err %.3f ms, R_b_c err %.3f deg, p_b_c err %.4f m, resets %d, init after %.2f s"
      % (ev["ate_rmse_m"], err["td_ms"], err["rotation_deg"], err["translation_m"], s["resets"],
         s["init"]["data_time_s"]))
assert s["resets"] == 0, s["resets"]
assert ev["ate_rmse_m"] < 0.08, ev["ate_rmse_m"]
assert abs(err["td_ms"]) < 2.0, err["td_ms"]
assert err["rotation_deg"] < 0.5, err["rotation_deg"]
assert err["translation_m"] < 0.04, err["translation_m"]
rows = open(os.path.join(out, "timing.csv")).read().splitlines()
assert len(rows) == s["frames"] + 1, "timing.csv must hold one row per frame"
assert s["estimator"] == "window" and s["cameras"] == ["cam0"], (s["estimator"], s["cameras"])
calibration = [line.split(",") for line in open(os.path.join(out, "calibration.csv")).read().splitlines()]
assert calibration[0] == ["#t[s]", "segment", "camera", "td_ms", "qx", "qy", "qz", "qw", "px", "py", "pz",
                          "intrinsics"], calibration[0]
poses = [line for line in open(os.path.join(out, "trajectory.tum")).read().splitlines() if not line.startswith("#")]
assert len(calibration) - 1 == len(poses), "calibration.csv: one row per pose and camera (one camera here)"
assert all(r[2] == "cam0" and r[11] == "" for r in calibration[1:]), "cam0 rows, intrinsics not estimated"
PY

# Backend and camera selection: refused with a message naming why, before any output is written.
expect_refusal() {  # expect_refusal MESSAGE ARGS...
  local message=$1; shift
  if "$run" --dataset "$work/sequence" --out "$work/refused" "$@" > /dev/null 2> "$work/refused.log"; then
    echo "vio_run $* must fail"; exit 1
  fi
  grep -q -- "$message" "$work/refused.log" || { echo "vio_run $*: no '$message' in:"; cat "$work/refused.log"; exit 1; }
}
expect_refusal "estimator msckf: not built yet" --backend msckf
expect_refusal "unknown estimator 'kalman'" --backend kalman
expect_refusal "'left' is not a camera name" --cameras left
expect_refusal "cam0 is listed twice" --cameras cam0,cam0
echo "backend and camera selection refused as expected"
