#!/usr/bin/env bash
# fuzz_seed_corpus.sh OUT_DIR : seed corpora for the test/fuzz harnesses, made at run time from the
# real EuRoC files in ../shared/data (beside the checkout; VIO_DATA_DIR overrides) and the repository's
# configs: short heads of the real CSV and TUM files (scripts/fuzz.sh caps inputs at 12 KB),
# the real sensor.yaml files, and a pipeline byte stream encoding the first real IMU samples.
# Nothing is written into the repository. Missing data files are skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
out="$1"
data="${VIO_DATA_DIR:-$PWD/../shared/data}"
for h in euroc_csv sensor_yaml options_yaml timeshift trajectory pipeline_input; do mkdir -p "$out/$h"; done

# head_seed SRC DEST LINES: the first LINES lines of SRC, if it exists.
head_seed() { [ -f "$1" ] && head -n "$3" "$1" > "$2" || true; }

mav0="$data/euroc_micro/mav0"
head_seed "$mav0/imu0/data.csv" "$out/euroc_csv/imu0.csv" 30
head_seed "$mav0/cam0/data.csv" "$out/euroc_csv/cam0.csv" 60
head_seed "$mav0/cam1/data.csv" "$out/euroc_csv/cam1.csv" 60
head_seed "$mav0/state_groundtruth_estimate0/data.csv" "$out/euroc_csv/groundtruth.csv" 15
head_seed "$data/kimera_online_alignment/mav0/gt0/data.csv" "$out/euroc_csv/gt0.csv" 15

for f in "$mav0"/*/sensor.yaml "$mav0/body.yaml" "$data"/euroc_calibration/kalibr_*.yaml; do
  [ -f "$f" ] && install -m 644 "$f" "$out/sensor_yaml/$(basename "$(dirname "$f")")_$(basename "$f")"
done
for f in configs/*.yaml; do install -m 644 "$f" "$out/options_yaml/"; done
install -m 644 test/fuzz/seeds/timeshift/* "$out/timeshift/"

for f in "$data"/euroc_groundtruth/*.txt "$data"/reference_estimates/*.txt "$data"/sim_trajectories/*.txt; do
  head_seed "$f" "$out/trajectory/$(basename "$f")" 30
done
head_seed "$mav0/state_groundtruth_estimate0/data.csv" "$out/trajectory/euroc_groundtruth.csv" 15

# The pipeline's byte stream (test/fuzz/pipeline_input_fuzz.cc): the first 400 real IMU samples,
# each value quantized to the harness's 0.02 steps around its level, with an image every 10.
if [ -f "$mav0/imu0/data.csv" ]; then
  python3 - "$mav0/imu0/data.csv" "$out/pipeline_input/euroc_imu_head.bin" <<'PY'
import sys
rows = [l.split(",") for l in open(sys.argv[1]) if not l.startswith("#")][:400]
def q(v, level):  # harness: value = level + 0.02 * (b - 128), b in 5..255
    return max(5, min(255, round((float(v) - level) / 0.02) + 128))
out = bytearray()
for i, r in enumerate(rows):
    out += bytes([0, 16] + [q(v, 0.0) for v in r[1:4]] + [q(r[4], 0.0), q(r[5], 0.0), q(r[6], 9.81)])
    if i % 10 == 9:
        out += bytes([2, 106, 0, 0, 0, i & 0xFF])
open(sys.argv[2], "wb").write(out)
PY
fi
echo "fuzz_seed_corpus: $(find "$out" -type f | wc -l) seed files in $out"
