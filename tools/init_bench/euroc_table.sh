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

python3 tools/init_bench/bench_table.py "$out/bench/summary.json" "$out/bench/runs.csv"
