#!/usr/bin/env bash
# README's main job on the built-in default: installs dependencies, builds, simulates the default
# sequence (Huang et al.'s circle, rendered images, true camera-IMU time offset +50 ms), then runs the
# frontend and the staged initializer benchmark on it. Results land in out/default/ (override with
# OUT=...); the summaries are printed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-out/default}
scripts/install_deps.sh
scripts/build.sh > build.log 2>&1 || { tail -n 30 build.log; exit 1; }
bin=build/tools
rm -rf "$out"
mkdir -p "$out"

echo "== 1/3 simulating configs/sim/huang_circle.yaml (td = +50 ms) into $out/sequence"
"$bin/sim/vio_sim" --scenario configs/sim/huang_circle.yaml --out "$out/sequence" --td_ms 50 --logtostderr=1 \
  2> "$out/sim.log"
tail -n 1 "$out/sim.log"

echo "== 2/3 frontend (vio_track) into $out/track"
"$bin/track/vio_track" --dataset "$out/sequence" --out "$out/track" --config configs/euroc_mono.yaml \
  > /dev/null 2> "$out/track.log"

echo "== 3/3 initializer from every 4 s, no prior on extrinsics or time offset (vio_init_bench) into $out/init"
"$bin/init_bench/vio_init_bench" --dataset "$out/sequence" --time_shifts_ms 0 --start_every_s 4 --out "$out/init" \
  --logtostderr=1 2> "$out/init.log"

echo
echo "frontend summary ($out/track/summary.json):"
cat "$out/track/summary.json"
echo
echo "initializer runs ($out/init/runs.csv):"
column -s, -t < "$out/init/runs.csv" 2>/dev/null || cat "$out/init/runs.csv"
echo
echo "initializer summary ($out/init/summary.json):"
cat "$out/init/summary.json"
