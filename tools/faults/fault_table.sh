#!/usr/bin/env bash
# The fault table (issue 17): each vio_faults fault on a rendered EuRoC-motion sequence and on a
# real-IMU hybrid; vio_run must finish, count the fault and recover, with the ATE of the tracked
# part against the clean run's.
#
#   tools/faults/fault_table.sh [BUILD_DIR] [OUT_DIR]
#
# Sequences (rendered once into SEQUENCES_DIR with configs/sim/euroc_room_realistic.yaml: image
# noise, blur, exposure changes; true td 0; as tools/real_imu/real_imu_table.sh does):
#   V1_02_sim   39 s of V1_02 motion with the simulated IMU; config configs/euroc_mono.yaml
#   V1_02_real  the same images with the real EuRoC V1_02 IMU (vio_sim --imu_from); config
#               configs/euroc_mono_real_imu.yaml
# Both without the solver's wall-clock cap (vio_run --max_solver_time_s 0), so that the machine's
# load does not change the results. Each fault is applied alone with vio_faults' defaults (faults in time at
# the middle of the image span, seed 1). Writes OUT_DIR/fault_table.csv and fault_table.md; ATE
# "whole" is one SE(3) alignment over every tracked state (the run's trajectory.tum), "segment" the
# longest tracking segment's; the ratio is whole / the clean run's whole.
#
# Environment (defaults in brackets): SEQUENCES_DIR [OUT_DIR/sequences], SEQUENCES [V1_02_sim
# V1_02_real], FAULTS [every fault], AT_S [vio_faults' default: the middle of the image span],
# MAX_SECONDS [0: whole sequence; vio_run --max_seconds], KEEP_RUNS [0; 1 reuses a run whose
# summary exists], TABLE_ONLY [0; 1 only writes the table from the runs there are]. Runs not made
# (yet) are rows marked "not run".
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${2:-out/fault_table}
sequences_dir=${SEQUENCES_DIR:-$out/sequences}
sequences=${SEQUENCES:-V1_02_sim V1_02_real}
faults=${FAULTS:-imu_gap_500ms black_frames imu_gap_100ms drop_burst imu_nan imu_saturated drop_random corrupt_png \
missing_png duplicate_rows out_of_order_rows truncated_lines cam_jitter saturated_frames}
at_s=${AT_S:-}
max_seconds=${MAX_SECONDS:-0}
keep_runs=${KEEP_RUNS:-0}
mkdir -p "$sequences_dir" "$out/runs"

base_config() {
  case $1 in
    *_real) echo configs/euroc_mono_real_imu.yaml ;;
    *) echo configs/euroc_mono.yaml ;;
  esac
}
# shellcheck source=tools/real_imu/sequences.sh
source tools/real_imu/sequences.sh
for name in $sequences; do
  [[ ${TABLE_ONLY:-0} == 1 ]] && break
  root=$sequences_dir/$name
  ensure_rendered "$build" "$sequences_dir" "$name"
  config=$(base_config "$name")
  for fault in clean $faults; do
    dir=$out/runs/${name}_$fault
    [[ $keep_runs == 1 && -f $dir/run/summary.json ]] && continue
    rm -rf "$dir" && mkdir -p "$dir"
    dataset=$root
    if [[ $fault != clean ]]; then
      "$build/tools/faults/vio_faults" --dataset "$root" --out "$dir/sequence" --faults "$fault" ${at_s:+--at_s $at_s} \
        > "$dir/faults.log" 2>&1 || { echo "vio_faults $fault on $name failed, see $dir/faults.log" >&2; exit 1; }
      dataset=$dir/sequence
    fi
    echo "$(date -u +%H:%M:%S) vio_run $name $fault (load: $(cut -d' ' -f1-3 /proc/loadavg))" >&2
    status=0
    nice -n 5 "$build/tools/run/vio_run" --dataset "$dataset" --out "$dir/run" --config "$config" \
      --max_seconds "$max_seconds" --max_solver_time_s 0 > "$dir/run.txt" 2> "$dir/run.log" || status=$?
    echo "$status" > "$dir/exit_status"
  done
done

python3 - "$out" $sequences -- clean $faults <<'PY'
import csv, json, os, sys

out = sys.argv[1]
split = sys.argv.index("--")
sequences, faults = sys.argv[2:split], sys.argv[split + 1:]

def counted(s, fault):
    """The counters of summary.json that show the fault, as 'name=value' text."""
    f = s["faults"]
    skipped, imu, frames = f["rows_skipped_by_reason"], f["imu"], f["frames"]
    parts = ["%s=%d" % (k, v) for k, v in sorted(skipped.items()) if not k.endswith("/gap")]
    if imu["gaps"]:
        parts.append("imu_gaps=%d (bridged %d, longest %.3f s)" % (imu["gaps"], imu["gaps_bridged"], imu["longest_gap_s"]))
    if imu["rejected"]:
        parts.append("imu_rejected=%d (saturated %d)" % (imu["rejected"], imu["rejected_saturated"]))
    for key in ["dropped", "images_unreadable", "without_features"]:
        if frames[key]:
            parts.append("frames_%s=%d" % (key, frames[key]))
    return "; ".join(parts) if parts else "-"

rows = []
for seq in sequences:
    clean_ate = None
    for fault in faults:
        d = os.path.join(out, "runs", "%s_%s" % (seq, fault))
        if not os.path.exists(os.path.join(d, "exit_status")):
            rows.append({"sequence": seq, "fault": fault, "vio_run_exit": None})
            continue
        status = int(open(os.path.join(d, "exit_status")).read())
        summary = os.path.join(d, "run", "summary.json")
        row = {"sequence": seq, "fault": fault, "vio_run_exit": status}
        if status == 0 and os.path.exists(summary):
            s = json.load(open(summary))
            whole = (s.get("evaluation_whole_run") or {}).get("ate_rmse_m")
            segment = (s.get("evaluation") or {}).get("ate_rmse_m")
            if fault == "clean":
                clean_ate = whole
            row.update({
                "counted": counted(s, fault),
                "resets": s["resets"],
                "continuations": s["faults"]["world_frame_continuations"],
                "frames_tracked": s["frames_tracked"],
                "frames": s["frames"],
                "ate_whole_m": whole,
                "ate_segment_m": segment,
                "ratio_to_clean": whole / clean_ate if whole is not None and clean_ate else None,
            })
        rows.append(row)

columns = ["sequence", "fault", "vio_run_exit", "counted", "resets", "continuations", "frames_tracked", "frames",
           "ate_whole_m", "ate_segment_m", "ratio_to_clean"]
with open(os.path.join(out, "fault_table.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=columns)
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in columns})

def fmt(v, digits=4):
    if v is None or v == "":
        return "-"
    return ("%." + str(digits) + "f") % v if isinstance(v, float) else str(v)

lines = ["| sequence | fault | finished | counted in summary.json | resets (continued) | tracked / frames | ATE whole (m) | ATE segment (m) | whole / clean |",
         "|---|---|---|---|---|---|---|---|---|"]
for r in rows:
    lines.append("| %s | %s | %s | %s | %s (%s) | %s / %s | %s | %s | %s |" % (
        r["sequence"], r["fault"],
        "not run" if r["vio_run_exit"] is None else "yes" if r["vio_run_exit"] == 0 else "no (exit %d)" % r["vio_run_exit"],
        r.get("counted", "-"), fmt(r.get("resets")), fmt(r.get("continuations")), fmt(r.get("frames_tracked")),
        fmt(r.get("frames")), fmt(r.get("ate_whole_m")), fmt(r.get("ate_segment_m")), fmt(r.get("ratio_to_clean"), 2)))
open(os.path.join(out, "fault_table.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
