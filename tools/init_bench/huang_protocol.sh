#!/usr/bin/env bash
# Huang, Liu & Wan's simulation protocol (Sec. VII-B) on rendered images: the circle of
# configs/sim/huang_circle.yaml for SEEDS seeds, each run with the camera-stamp shifts SHIFTS_MS.
#
#   tools/init_bench/huang_protocol.sh [BUILD_DIR] [OUT_DIR]
#
# Renders seeds 1..SEEDS with true td = 0 into OUT_DIR/sequences/seed_N (kept when already
# rendered), then runs vio_init_bench on all of them with one start per sequence (at its first
# image) and a WINDOW_S data window, and prints one row per shift and an overall row (success and
# the median errors, biases included) and the failures by reason. Shifting the camera stamps by +X ms
# makes the true td -X ms (vio/core/time.h); vio_init_bench accounts for it.
#
# Environment (defaults in brackets): SEEDS [25], SHIFTS_MS [0,50,-50,100,-100], WINDOW_S [10],
# CONFIG [configs/euroc_mono.yaml].
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${2:-out/huang_protocol}
seeds=${SEEDS:-25}
shifts=${SHIFTS_MS:-0,50,-50,100,-100}
window=${WINDOW_S:-10}
config=${CONFIG:-configs/euroc_mono.yaml}
# Larger than any sequence: the single start at 0 s is the only one.
one_start_every_s=1000

mkdir -p "$out"
roots=()
for seed in $(seq 1 "$seeds"); do
  root="$out/sequences/seed_$seed"
  if [[ ! -f "$root/mav0/truth.yaml" && ! -f "$root/truth.yaml" ]]; then
    echo "rendering seed $seed into $root" >&2
    "$build/tools/sim/vio_sim" --scenario configs/sim/huang_circle.yaml --seed "$seed" --td_ms 0 --out "$root" \
      > "$out/render_seed_$seed.log" 2>&1
  fi
  roots+=("$root")
done

dataset=$(IFS=,; echo "${roots[*]}")
echo "vio_init_bench on $seeds seeds, shifts $shifts ms" >&2
"$build/tools/init_bench/vio_init_bench" --dataset "$dataset" --time_shifts_ms "$shifts" \
  --start_every_s "$one_start_every_s" --window_s "$window" --config "$config" --out "$out/bench" \
  > "$out/bench.log" 2>&1

python3 tools/init_bench/bench_table.py "$out/bench/summary.json" "$out/bench/runs.csv"
