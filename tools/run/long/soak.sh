#!/usr/bin/env bash
# Soak: MINUTES of Huang et al.'s circle through the whole pipeline (vio_run on images), with the
# resident memory and the per-frame time (wall and the pipeline thread's processor time) of every
# minute of data, and a plot of both.
#
#   tools/run/long/soak.sh [BUILD_DIR] [OUT_DIR]
#
# Environment (defaults in brackets): MINUTES [30], TD_MS [50], CONFIG [configs/euroc_mono.yaml].
#
# Rendering MINUTES of 640x640 images takes longer than the run itself, so the motion is made
# periodic and the images of one lap are reused: the circle's roll and pitch periods are set to
# 2.5 s and 4 s (3.1 s and 4.3 s in the paper's setup; slower ones, 4 s and 5 s, left the
# initializer without enough rotation for the extrinsic translation for over a minute), which
# divide its 20 s lap, so the body pose at t and t + 20 s is the same, and so is the
# image (same scene and seed; this scenario has no pixel noise, blur or exposure change). Two laps are rendered
# (the images of every phase, away from the sequence ends); the long sequence is simulated at
# feature level (IMU with its own noise and bias walk, groundtruth, truth.yaml) and its cam0 frames
# are links to the rendered image of the same lap phase. The script checks the periodicity on the
# rendered laps (the frames one lap apart are byte-identical) before it runs.
set -euo pipefail
cd "$(dirname "$0")/../../.."
build=${1:-build}
out=${2:-out/soak}
minutes=${MINUTES:-30}
td_ms=${TD_MS:-50}
config=${CONFIG:-configs/euroc_mono.yaml}
seconds=$((minutes * 60))
lap_s=20
mkdir -p "$out"

scenario() {  # scenario LAPS DURATION_S OUT_FILE
  sed -e "s/^\( *laps:\) *[0-9.]*/\1 $1.0/" -e "s/^\( *duration_s:\) *[0-9.]*/\1 $2.0/" \
    -e "s/^\( *roll_period_s:\) *[0-9.]*/\1 2.5/" -e "s/^\( *pitch_period_s:\) *[0-9.]*/\1 4.0/" \
    configs/sim/huang_circle.yaml > "$3"
  grep -q "laps: $1.0" "$3" && grep -q "duration_s: $2.0" "$3" && grep -q "roll_period_s: 2.5" "$3" &&
    grep -q "pitch_period_s: 4.0" "$3" || { echo "could not edit $3" >&2; exit 1; }
}
scenario 2 $((2 * lap_s)) "$out/laps.yaml"
scenario $((seconds / lap_s)) "$seconds" "$out/long.yaml"
# The long sequence's features.csv only lists its frame stamps here: one observation per frame.
sed -i -e "s/^\( *max_per_frame:\) *[0-9]*/\1 1/" "$out/long.yaml"

if [[ ! -f "$out/laps/mav0/cam0/data.csv" ]]; then
  echo "rendering two laps into $out/laps" >&2
  "$build/tools/sim/vio_sim" --scenario "$out/laps.yaml" --td_ms "$td_ms" --out "$out/laps" > "$out/laps.log" 2>&1
fi
if [[ ! -f "$out/sequence/mav0/cam0/data.csv" ]]; then
  echo "simulating $minutes min at feature level into $out/sequence" >&2
  rm -rf "$out/sequence"
  "$build/tools/sim/vio_sim" --scenario "$out/long.yaml" --td_ms "$td_ms" --features_only --out "$out/sequence" \
    > "$out/sequence.log" 2>&1
  python3 - "$out/laps/mav0" "$out/sequence/mav0" "$lap_s" <<'PY'
import hashlib, os, sys
laps, long_, lap_s = sys.argv[1], sys.argv[2], int(sys.argv[3])
lap_ns = lap_s * 10**9
rows = [l.strip().split(",") for l in open(os.path.join(laps, "cam0/data.csv")) if not l.startswith("#")]
images = {int(t): os.path.abspath(os.path.join(laps, "cam0/data", name)) for t, name in rows}
t0 = min(images)
def md5(path): return hashlib.md5(open(path, "rb").read()).hexdigest()
# Periodicity: every frame of the first lap equals the frame one lap later.
pairs = [(t, t + lap_ns) for t in images if t + lap_ns in images]
assert len(pairs) > 300, "too few frames one lap apart: %d" % len(pairs)
bad = [t for t, u in pairs if md5(images[t]) != md5(images[u])]
assert not bad, "%d of %d frames differ from the frame one lap later (first at %d ns)" % (len(bad), len(pairs), bad[0])
print("periodicity: %d frame pairs one lap apart, all byte-identical" % len(pairs))
# The long sequence's frame stamps (features.csv) -> the rendered frame of the same phase.
stamps = sorted({int(l.split(",")[0]) for l in open(os.path.join(long_, "features.csv")) if not l.startswith("#")})
steps = {b - a for a, b in zip(stamps, stamps[1:])}
assert len(steps) == 1, "the frame stamps are not evenly spaced: %s" % sorted(steps)[:5]
by_phase = {(t - t0) % lap_ns: p for t, p in images.items()}
os.makedirs(os.path.join(long_, "cam0/data"), exist_ok=True)
with open(os.path.join(long_, "cam0/data.csv"), "w") as out:
    out.write("#timestamp [ns],filename\n")
    for t in stamps:
        source = by_phase.get((t - t0) % lap_ns)
        assert source, "no rendered frame for the lap phase of %d ns" % t
        name = "%d.png" % t
        os.symlink(source, os.path.join(long_, "cam0/data", name))
        out.write("%d,%s\n" % (t, name))
os.symlink(os.path.abspath(os.path.join(laps, "cam0/sensor.yaml")), os.path.join(long_, "cam0/sensor.yaml"))
print("cam0: %d frames linked to %d rendered ones" % (len(stamps), len(by_phase)))
PY
fi

echo "vio_run on $out/sequence; progress in $out/run.log" >&2
uptime > "$out/load.txt"
nice -n 5 "$build/tools/run/vio_run" --dataset "$out/sequence" --out "$out/run" --config "$config" \
  --progress_every_s 60 > "$out/run.txt" 2> "$out/run.log" &
run_pid=$!
# Outside view while it runs (also there if the run is cut short): wall s, VmRSS kB, CPU ticks.
while kill -0 "$run_pid" 2> /dev/null; do
  echo "$SECONDS $(awk '/VmRSS/ {print $2}' /proc/$run_pid/status 2> /dev/null) $(awk '{print $14 + $15}' \
    /proc/$run_pid/stat 2> /dev/null) $(cut -d' ' -f1 /proc/loadavg)" >> "$out/rss_samples.txt"
  sleep 30
done
wait "$run_pid"
uptime >> "$out/load.txt"
python=python3; [[ -x .venv/batch/bin/python ]] && python=.venv/batch/bin/python
"$python" tools/run/long/plot_soak.py "$out/run/summary.json" "$out/soak.png" | tee "$out/soak.txt"
