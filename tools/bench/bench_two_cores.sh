#!/usr/bin/env bash
# Two-core benchmark (issue 15): vio_run on one core (taskset -c CPU0, --pipeline_threads 1, the
# one-core figure), on one core with the staged frontend (--frontend_prediction_lag LAG) and on two
# cores (taskset -c CPU0,CPU1, --pipeline_threads 2 with the same lag: the frontends of frames
# k+1 .. k+LAG on their own thread while the estimator takes frame k), PNG decoding on the replay's thread in all (--prefetch_images
# 0). Prints per run the throughput (frames per wall second over the whole run, data seconds per
# wall second), the image-in to pose-out latency (median, p99), ATE and td error, the medians of the
# frontend's and the estimator's processor time per frame (timing.csv), the load average before and
# after; then the two-core / one-core throughput ratio, and whether the two-thread trajectory is
# byte-identical to the one-thread one with the lag (it must be). These runs replay as fast as the
# pipeline goes, so their latency holds the replay's queueing; the live-system latency comes from
# two more runs at real time (--replay_rate 1, one core and two cores): the wait for the IMU that
# covers a frame's exposure (td +50 ms here) plus the processing.
#
#   tools/bench/bench_two_cores.sh [BUILD_DIR] [SEQUENCE_DIR] [OUT_DIR]
#
# SEQUENCE_DIR defaults to the default sequence (rendered into OUT_DIR/sequence when missing, as
# scripts/run_default.sh makes it). Environment: CPU0 [0], CPU1 [1], REPEATS [1] (the three runs
# repeated in turn), LAG [12] (vio_run's two-thread default), LIVE [1] (0: no real-time runs), CONFIG [configs/batch/uncapped_solver.yaml] (no wall-clock solver cap, so that
# the estimates do not depend on the load).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${3:-out/bench_two_cores}
seq=${2:-$out/sequence}
cpu0=${CPU0:-0}
cpu1=${CPU1:-1}
repeats=${REPEATS:-1}
lag=${LAG:-12}
config=${CONFIG:-configs/batch/uncapped_solver.yaml}
mkdir -p "$out"

if [[ ! -d "$seq/mav0" ]]; then
  echo "rendering the default sequence (configs/sim/huang_circle.yaml, td +50 ms) into $seq" >&2
  "$build/tools/sim/vio_sim" --scenario configs/sim/huang_circle.yaml --out "$seq" --td_ms 50 > "$out/sim.log" 2>&1
fi
load() { uptime | sed 's/.*load average: //'; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
for r in $(seq 1 "$repeats"); do
  modes=(one_core one_core_lag two_cores)
  [[ $r == 1 && ${LIVE:-1} == 1 ]] && modes+=(live_one_core live_two_cores)
  for mode in "${modes[@]}"; do
    case $mode in
      one_core) cpus=$cpu0 flags=(--pipeline_threads 1) ;;
      one_core_lag) cpus=$cpu0 flags=(--pipeline_threads 1 --frontend_prediction_lag "$lag") ;;
      two_cores) cpus=$cpu0,$cpu1 flags=(--pipeline_threads 2 --frontend_prediction_lag "$lag") ;;
      live_one_core) cpus=$cpu0 flags=(--pipeline_threads 1 --replay_rate 1) ;;
      live_two_cores) cpus=$cpu0,$cpu1 flags=(--pipeline_threads 2 --frontend_prediction_lag "$lag" --replay_rate 1) ;;
    esac
    dir="$out/$mode.$r"
    before=$(load)
    taskset -c "$cpus" "$build/tools/run/vio_run" --dataset "$seq" --out "$dir" --config "$config" \
      --prefetch_images 0 "${flags[@]}" > "$dir.txt" 2> "$dir.log"
    python3 - "$dir" "$mode" "$cpus" "$before" "$(load)" <<'PY'
import csv, json, statistics, sys

d, mode, cpus, before, after = sys.argv[1:]
s = json.load(open(d + "/summary.json"))
sp = s["speed"]
rows = list(csv.DictReader(open(d + "/timing.csv")))
front = [float(r["frontend_cpu_ms"]) for r in rows if r["#t_cam_ns"] and r["stage"] != "rejected"]
est = [float(r["estimator_cpu_ms"]) for r in rows if r["stage"] == "tracking"]
print("%-14s cpus %-4s %5.1f frames/s  %.2fx real time  latency %6.1f / %6.1f ms (median / p99)  "
      "ATE %.4f m  td err %+.3f ms  cpu/frame: frontend %.2f, estimator %.2f ms  load %s -> %s"
      % (mode, cpus, sp["frames_per_s"], sp["x_real_time"], sp["image_to_pose_ms_median"], sp["image_to_pose_ms_p99"],
         s["evaluation"]["ate_rmse_m"], s["calibration_error"]["td_ms"], statistics.median(front),
         statistics.median(est), before, after))
PY
  done
  python3 - "$out" "$r" <<'PY'
import json, sys

out, r = sys.argv[1:]
fps = {m: json.load(open("%s/%s.%s/summary.json" % (out, m, r)))["speed"]["frames_per_s"]
       for m in ("one_core", "one_core_lag", "two_cores")}
print("repeat %s: two cores / one core = %.2fx (against one core with the lag: %.2fx)"
      % (r, fps["two_cores"] / fps["one_core"], fps["two_cores"] / fps["one_core_lag"]))
PY
  if cmp -s "$out/one_core_lag.$r/trajectory.tum" "$out/two_cores.$r/trajectory.tum"; then
    echo "repeat $r: two-thread trajectory.tum byte-identical to the one-thread one with lag $lag"
  else
    echo "repeat $r: two-thread trajectory.tum DIFFERS from the one-thread one with lag $lag"
  fi
done
# This host's speed per core drifts by up to 30 % within minutes, so single repeats scatter: the
# medians over the repeats are the figure to quote.
python3 - "$out" "$repeats" <<'PY'
import json, statistics, sys

out, repeats = sys.argv[1], int(sys.argv[2])
fps = {m: [json.load(open("%s/%s.%d/summary.json" % (out, m, r)))["speed"]["frames_per_s"] for r in range(1, repeats + 1)]
       for m in ("one_core", "two_cores")}
ratios = [t / o for t, o in zip(fps["two_cores"], fps["one_core"])]
print("over %d repeats: one core median %.1f frames/s, two cores %.1f; ratio of the medians %.2fx, median of the "
      "per-repeat ratios %.2fx (range %.2f-%.2fx)"
      % (repeats, statistics.median(fps["one_core"]), statistics.median(fps["two_cores"]),
         statistics.median(fps["two_cores"]) / statistics.median(fps["one_core"]), statistics.median(ratios),
         min(ratios), max(ratios)))
PY
