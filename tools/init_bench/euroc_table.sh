#!/usr/bin/env bash
# Initializer benchmark table on rendered sequences driven by EuRoC groundtruth trajectories.
#
#   tools/init_bench/euroc_table.sh [BUILD_DIR] [OUT_DIR]
#
# For every trajectory in SEQUENCES ("name:start_s", seconds skipped after the groundtruth's first
# pose, e.g. to skip a static start), renders DURATION_S seconds with configs/sim/euroc_room.yaml
# (true td = 0; kept when already rendered), then runs vio_init_bench with the camera-stamp shifts
# SHIFTS_MS and a start every START_EVERY_S seconds (while a whole WINDOW_S of data remains), and
# prints one row per shift and an overall row from the summaries. The frontend tracks each
# sequence once; every run replays those tracks from its start.
#
# Environment (defaults in brackets): SEQUENCES [V1_01_easy:4 V2_01_easy:3 V1_02_medium:3],
# DURATION_S [30], SHIFTS_MS [-200,-100,-50,0,50,100,200], START_EVERY_S [5], WINDOW_S [10],
# CONFIG [configs/euroc_mono.yaml].
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${2:-out/init_table}
sequences=${SEQUENCES:-V1_01_easy:4 V2_01_easy:3 V1_02_medium:3}
duration=${DURATION_S:-30}
shifts=${SHIFTS_MS:--200,-100,-50,0,50,100,200}
start_every=${START_EVERY_S:-5}
window=${WINDOW_S:-10}
config=${CONFIG:-configs/euroc_mono.yaml}
groundtruth=../shared/data/euroc_groundtruth

mkdir -p "$out"
roots=()
for entry in $sequences; do
  name=${entry%%:*}
  start=${entry#*:}
  root="$out/sequences/$name"
  if [[ ! -f "$root/mav0/truth.yaml" && ! -f "$root/truth.yaml" ]]; then
    echo "rendering $name ($duration s from $start s) into $root" >&2
    "$build/tools/sim/vio_sim" --scenario configs/sim/euroc_room.yaml --trajectory "$groundtruth/$name.txt" \
      --start_s "$start" --duration_s "$duration" --td_ms 0 --out "$root" > "$out/render_$name.log" 2>&1
  fi
  roots+=("$root")
done

dataset=$(IFS=,; echo "${roots[*]}")
echo "vio_init_bench on $dataset" >&2
"$build/tools/init_bench/vio_init_bench" --dataset "$dataset" --time_shifts_ms "$shifts" \
  --start_every_s "$start_every" --window_s "$window" --config "$config" --out "$out/bench" \
  > "$out/bench.log" 2>&1

python3 - "$out/bench/summary.json" "$out/bench/runs.csv" <<'EOF'
import csv, json, statistics, sys
summary = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
def fmt(v, f):
    return "-" if v is None else f.format(v)
def median(key, subset):
    values = [float(r[key]) for r in subset if r["success"] == "1"]
    return statistics.median(values) if values else None
print("| shift ms | runs | success | time to init s | rot deg | trans cm | td ms | scale % | gravity deg | attempt ms (sfm+joint) |")
print("|---|---|---|---|---|---|---|---|---|---|")
groups = sorted(summary["per_shift_ms"].items(), key=lambda kv: float(kv[0])) + [("all", summary["overall"])]
for key, s in groups:
    subset = [r for r in rows if key == "all" or float(r["shift_ms"]) == float(key)]
    ok = [r for r in subset if r["success"] == "1"]
    attempt = "-" if not ok else "{:.0f} ({:.0f}+{:.0f})".format(
        statistics.median([sum(float(r[k]) for k in ("sfm_ms", "gyro_ms", "joint_ms", "linear_ms", "refine_ms"))
                           for r in ok]), median("sfm_ms", subset), median("joint_ms", subset))
    trans = None if s["trans_err_m"] is None else 100.0 * s["trans_err_m"]
    print("| {} | {} | {:.0f}% | {} | {} | {} | {} | {} | {} | {} |".format(
        key, s["runs"], 100.0 * s["success_rate"], fmt(s["time_to_init_s_median"], "{:.1f}"),
        fmt(s["rot_err_deg"], "{:.3f}"), fmt(trans, "{:.2f}"), fmt(s["td_err_ms"], "{:.2f}"),
        fmt(s["scale_err_pct"], "{:.2f}"), fmt(s["gravity_err_deg"], "{:.3f}"), attempt))
failures = {}
for r in rows:
    if r["success"] != "1":
        failures[r["reason"]] = failures.get(r["reason"], 0) + 1
print("failures by reason:", failures if failures else "none")
EOF
