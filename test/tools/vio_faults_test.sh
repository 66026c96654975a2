#!/usr/bin/env bash
# vio_faults_test.sh VIO_SIM VIO_FAULTS VIO_RUN SCENARIO CONFIG PYTHON3
#
# Renders 16 s of Huang et al.'s circle, writes two degraded copies with vio_faults and runs
# vio_run on each; summary.json must count every fault and the pipeline must recover:
#   gap:    a 500 ms IMU gap while tracking, bridged without a reset;
#   rows:   NaN and saturated IMU bursts, duplicated, swapped and cut rows in both CSVs (and their last
#           lines cut without a line end), corrupt and missing PNGs (two vio_faults passes, the
#           second on the first's copy).
# (The reset and the continued world frame after it are PipelineTest's: a re-initialization
# needs as much data as the first, more than a short ctest case.)
set -euo pipefail
sim=$1 faults=$2 run=$3 scenario=$4 config=$5 python=$6
work=$(mktemp -d "${TMPDIR:-/tmp}/vio_faults_test.XXXXXX")
trap 'rm -rf "$work"' EXIT

"$sim" --scenario "$scenario" --out "$work/clean" --duration_s 16 --td_ms 30 --logtostderr=1 \
  2> "$work/sim.log" || { tail -n 20 "$work/sim.log"; exit 1; }

degrade() {  # degrade SOURCE OUT ARGS...
  local source=$1 out=$2
  shift 2
  "$faults" --dataset "$source" --out "$out" "$@" > "$out.faults.log" 2>&1 || { cat "$out.faults.log"; exit 1; }
}
degrade "$work/clean" "$work/gap" --faults imu_gap_500ms --at_s 12.5
degrade "$work/clean" "$work/nan" --faults imu_nan --at_s 12
degrade "$work/nan" "$work/rows" --faults imu_saturated,duplicate_rows,out_of_order_rows,truncated_lines,corrupt_png,missing_png \
  --at_s 13 --random_from_s 1 --seed 3

for case in gap rows; do
  "$run" --dataset "$work/$case" --out "$work/$case.run" --config "$config" > /dev/null 2> "$work/$case.log" ||
    { echo "vio_run failed on $case"; tail -n 40 "$work/$case.log"; exit 1; }
done

"$python" - "$work" <<'PY'
import json, os, sys

work = sys.argv[1]
def load(case):
    return json.load(open(os.path.join(work, case + ".run", "summary.json")))

def report(case, s):
    f, ev, whole = s["faults"], s["evaluation"] or {}, s["evaluation_whole_run"] or {}
    print("%-4s resets %d, continuations %d, tracked %d, ATE longest segment %s m, whole run %s m; faults %s"
          % (case, s["resets"], f["world_frame_continuations"], s["frames_tracked"], ev.get("ate_rmse_m"),
             whole.get("ate_rmse_m"), json.dumps(f)))

gap = load("gap")
report("gap", gap)
recorded = json.load(open(os.path.join(work, "gap", "faults.json")))["faults"][0]
assert abs(recorded["gap_s"] - 0.5) < 0.011, recorded
imu = gap["faults"]["imu"]
assert imu["gaps"] == 1 and imu["gaps_bridged"] == 1, imu
assert abs(imu["longest_gap_s"] - recorded["gap_s"]) < 1e-6, imu
assert gap["faults"]["rows_skipped_by_reason"].get("imu0/gap") == 1, gap["faults"]
assert gap["resets"] == 0, gap["resets"]
assert gap["evaluation"]["ate_rmse_m"] < 0.08, gap["evaluation"]

rows = load("rows")
report("rows", rows)
skipped, imu, frames = rows["faults"]["rows_skipped_by_reason"], rows["faults"]["imu"], rows["faults"]["frames"]
assert skipped.get("imu0/non_finite", 0) >= 8, skipped          # the 10-row NaN burst (cut lines may take some)
assert imu["rejected_saturated"] >= 8, imu                       # the 10-row saturated burst
for key in ["imu0/duplicate_stamp", "cam0/duplicate_stamp", "imu0/stamp_not_increasing", "cam0/stamp_not_increasing"]:
    assert skipped.get(key, 0) >= 1, (key, skipped)
# 5 cut lines per file. An IMU line cut inside its last number still parses (a shorter number):
# that fault cannot be seen; most cuts leave too few fields or an empty one.
imu_cut = sum(skipped.get("imu0/" + r, 0) for r in ["wrong_column_count", "malformed"])
assert imu_cut >= 3, skipped
# The last line of each file is cut too and left without its line end: seen whatever the cut.
for key in ["imu0/last_line_unterminated", "cam0/last_line_unterminated"]:
    assert skipped.get(key) == 1, (key, skipped)
# A camera line cut inside its stamp has one field; cut inside the file name, it lists a missing file.
cam_cut = sum(skipped.get("cam0/" + r, 0) for r in ["wrong_column_count", "malformed", "image_missing"])
assert cam_cut >= 8, skipped                                      # with the 5 missing PNGs
assert frames["images_listed_missing"] >= 5, frames               # 5 missing PNGs (and cut file names)
assert frames["images_unreadable"] >= 4, frames                   # 5 corrupt PNGs (a cut line may take one)
assert imu["gaps"] >= 1, imu                                      # the bursts' rows are gone: gaps
assert rows["init"]["initialized"] and rows["frames_tracked"] > 50, rows["frames_tracked"]
assert rows["evaluation_whole_run"]["ate_rmse_m"] < 0.1, rows["evaluation_whole_run"]

print("every fault counted; recovered from each")
PY
