#!/usr/bin/env bash
# One-core speed benchmark (issue 15): vio_run and, when it is built, OpenVINS on the same sequence
# and the same core, back to back, each decoding its PNGs on its own thread. Prints per stage the
# median and p99 processor time of the pipeline thread (vio_run's timing.csv), the wall-clock frame
# time, the real-time factor and the ATE of both, with the load (uptime) before and after each run.
#
#   tools/bench/bench_vs_openvins.sh [BUILD_DIR] [SEQUENCE_DIR] [OUT_DIR]
#
# SEQUENCE_DIR: an EuRoC ASL folder with mav0/state_groundtruth_estimate0 (default: the default
# sequence, rendered into OUT_DIR/sequence when missing, as scripts/run_default.sh makes it).
# Environment (defaults in brackets):
#   CPU [0]           core for taskset
#   CONFIG [configs/batch/uncapped_solver.yaml]  vio_run config (no wall-clock solver cap: the
#                     result does not depend on the load)
#   OV_PEER_DIR       folder of the OpenVINS peer harness (its run.sh; /work/shared/peers/openvins
#                     on the team machine); OV_WORK: its build folder (see its build.sh). OpenVINS
#                     is skipped, saying so, when the driver is not built.
#   OV_VARIANT [A]    run.sh variant (A: true extrinsic prior, td prior 0)
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${3:-out/bench}
seq=${2:-$out/sequence}
cpu=${CPU:-0}
config=${CONFIG:-configs/batch/uncapped_solver.yaml}
mkdir -p "$out"

if [[ ! -d "$seq/mav0" ]]; then
  echo "rendering the default sequence (configs/sim/huang_circle.yaml, td +50 ms) into $seq" >&2
  "$build/tools/sim/vio_sim" --scenario configs/sim/huang_circle.yaml --out "$seq" --td_ms 50 > "$out/sim.log" 2>&1
fi
gt="$seq/mav0/state_groundtruth_estimate0/data.csv"

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'); core $cpu"
echo "== vio_run (load before: $(uptime | sed 's/.*load average: //'))"
taskset -c "$cpu" "$build/tools/run/vio_run" --dataset "$seq" --out "$out/vio_run" --config "$config" \
  --prefetch_images 0 > "$out/vio_run.txt" 2> "$out/vio_run.log"
echo "   (load after: $(uptime | sed 's/.*load average: //'))"
python3 tools/bench/timing_table.py "$out/vio_run"
python3 - "$out/vio_run/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["speed"]
print("vio_run wall clock: frame median %.2f ms, p99 %.2f ms; %.2fx real time with PNG decoding on the same thread"
      % (s["frame_total_ms_median"], s["frame_total_ms_p99"], s["x_real_time"]))
PY

driver="${OV_WORK:-${TMPDIR:-/tmp}/ov_peer_work}/build_driver/ov_euroc_driver"
if [[ -z "${OV_PEER_DIR:-}" || ! -x "$driver" ]]; then
  echo "== OpenVINS skipped: set OV_PEER_DIR (the peer harness) and OV_WORK (its build, driver $driver)"
  exit 0
fi
echo "== OpenVINS variant ${OV_VARIANT:-A} (load before: $(uptime | sed 's/.*load average: //'))"
CPU=$cpu "$OV_PEER_DIR/run.sh" "$seq" "$out/openvins" "${OV_VARIANT:-A}" > "$out/openvins.txt" 2>&1 ||
  { echo "OpenVINS failed: see $out/openvins.txt"; exit 1; }
echo "   (load after: $(uptime | sed 's/.*load average: //'))"
"$build/tools/eval/vio_eval" --groundtruth "$gt" --estimate "$out/openvins/trajectory.tum" --align se3 \
  --json "$out/openvins/ate.json" > /dev/null 2>&1 || true
python3 - "$out/openvins" <<'PY'
import csv, json, os, sys
sys.path.insert(0, "tools/bench")
from timing_table import percentile
run = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(run, "timing.csv"))))
proc = [float(r["proc_ms"]) for r in rows]
s = json.load(open(os.path.join(run, "summary.json")))
ate = json.load(open(os.path.join(run, "ate.json"))).get("ate_rmse_m") if os.path.exists(os.path.join(run, "ate.json")) else None
print("OpenVINS wall clock (feed_measurement_camera): frame median %.2f ms, p99 %.2f ms over %d frames; summary: %s; ATE %s m"
      % (percentile(proc, 0.5), percentile(proc, 0.99), len(proc), json.dumps(s), ate))
PY
