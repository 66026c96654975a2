#!/usr/bin/env bash
# Memory and speed over a long sequence: renders Huang et al.'s circle for MINUTES minutes (one lap
# every 20 s, true td = TD_MS) and runs the whole pipeline (vio_run) on it, then prints the peak
# RSS after each minute of data, the speed and the trajectory error.
#
#   tools/run/long/long_run.sh [BUILD_DIR] [OUT_DIR]
#
# Environment (defaults in brackets): MINUTES [10], TD_MS [50], CONFIG [configs/euroc_mono.yaml].
# The rendered sequence (about 170 MB per minute) is kept in OUT_DIR/sequence and reused.
set -euo pipefail
cd "$(dirname "$0")/../../.."
build=${1:-build}
out=${2:-out/long_run}
minutes=${MINUTES:-10}
td_ms=${TD_MS:-50}
config=${CONFIG:-configs/euroc_mono.yaml}
seconds=$((minutes * 60))

mkdir -p "$out"
scenario="$out/huang_circle_${minutes}min.yaml"
# The paper's circle, stretched: as many 20 s laps as fit in the duration.
sed -e "s/^\( *laps:\) *[0-9.]*/\1 $((seconds / 20)).0/" -e "s/^\( *duration_s:\) *[0-9.]*/\1 ${seconds}.0/" \
  configs/sim/huang_circle.yaml > "$scenario"
grep -q "laps: $((seconds / 20)).0" "$scenario" && grep -q "duration_s: ${seconds}.0" "$scenario" ||
  { echo "could not set laps/duration in $scenario" >&2; exit 1; }

if [[ ! -f "$out/sequence/mav0/truth.yaml" && ! -f "$out/sequence/truth.yaml" ]]; then
  echo "rendering $minutes min into $out/sequence" >&2
  "$build/tools/sim/vio_sim" --scenario "$scenario" --td_ms "$td_ms" --out "$out/sequence" > "$out/render.log" 2>&1
fi

echo "vio_run on $out/sequence; progress in $out/run.log" >&2
"$build/tools/run/vio_run" --dataset "$out/sequence" --out "$out/run" --config "$config" --progress_every_s 60 \
  > "$out/run.txt" 2> "$out/run.log"

python3 - "$out/run/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
mem, speed, ev = s["memory"], s["speed"], s["evaluation"] or {}
print("peak RSS (MiB) after each minute of data:", ", ".join("%.0f" % v for v in mem["peak_rss_mb_by_data_minute"]))
print("peak RSS at the end: %.0f MiB" % mem["peak_rss_mb"])
print("%.0f s of data in %.0f s: %.2fx real time; frame median %.1f ms, p99 %.1f ms"
      % (speed["data_s"], speed["wall_s"], speed["x_real_time"], speed["frame_total_ms_median"], speed["frame_total_ms_p99"]))
print("resets %d; ATE %s m over %s poses" % (s["resets"], ev.get("ate_rmse_m"), ev.get("matched_poses")))
PY
