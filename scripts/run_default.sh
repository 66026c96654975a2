#!/usr/bin/env bash
# README's main job on the built-in default: installs dependencies, builds, simulates the default
# sequence (Huang et al.'s circle, rendered images, true camera-IMU time offset +50 ms), then runs
# the whole pipeline on it (vio_run: frontend, initializer with no prior on extrinsics or time
# offset, sliding-window estimator) and prints the trajectory error (ATE, SE(3) alignment) and the
# calibration errors against the simulator's truth. Results land in out/default/ (override with
# OUT=...).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-out/default}
scripts/install_deps.sh
scripts/build.sh > build.log 2>&1 || { tail -n 30 build.log; exit 1; }
bin=build/tools
rm -rf "$out"
mkdir -p "$out"

echo "== 1/2 simulating configs/sim/huang_circle.yaml (td = +50 ms) into $out/sequence"
"$bin/sim/vio_sim" --scenario configs/sim/huang_circle.yaml --out "$out/sequence" --td_ms 50 --logtostderr=1 \
  2> "$out/sim.log"
tail -n 1 "$out/sim.log"

echo "== 2/2 whole pipeline (vio_run) into $out/run; progress in $out/run.log"
"$bin/run/vio_run" --dataset "$out/sequence" --out "$out/run" --config configs/euroc_mono.yaml \
  > "$out/run.txt" 2> "$out/run.log" || { tail -n 30 "$out/run.log"; exit 1; }
grep -E "initialized at|estimator failed|initializer gave up" "$out/run.log" || true

echo
python3 - "$out/run/summary.json" <<'PY'
import json, sys

s = json.load(open(sys.argv[1]))
init, speed = s["init"], s["speed"]
if not init["initialized"]:
    print("not initialized: %s (%s)" % (init["last_reason"], init["last_message"]))
    sys.exit(0)
print("initialized after %.2f s of data; %d of %d frames tracked; %d reset(s)"
      % (init["data_time_s"], s["frames_tracked"], s["frames"], s["resets"]))
ev = s["evaluation"]
if ev and "ate_rmse_m" in ev:
    print("ATE (SE3 alignment, %d poses): %.4f m RMSE, rotation %.3f deg RMSE"
          % (ev["matched_poses"], ev["ate_rmse_m"], ev["ate_rot_rmse_deg"]))
err, truth, final = s["calibration_error"], s["truth"], s["final"]
print("time offset:  %.3f ms (truth %.3f ms, error %+.3f ms)" % (final["td_ms"], truth["td_ms"], err["td_ms"]))
print("extrinsic:    rotation error %.3f deg, translation error %.4f m" % (err["rotation_deg"], err["translation_m"]))
print("speed:        %.2fx real time (pipeline alone %.2fx; images decoded %d ahead on a second thread, waited %.1f ms per frame), %.1f ms per frame median (p99 %.1f ms)"
      % (speed["x_real_time"], speed["x_real_time_pipeline"], speed["prefetch_images"], speed["image_read_ms_mean"],
         speed["frame_total_ms_median"], speed["frame_total_ms_p99"]))
PY
echo
echo "summary: $out/run/summary.json; trajectory: $out/run/trajectory.tum; calibration over time: $out/run/calibration.csv"
