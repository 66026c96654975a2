#!/usr/bin/env bash
# Time-shift sweep of the whole pipeline (vio_run) on rendered sequences driven by EuRoC
# groundtruth trajectories, with time-offset estimation on and off.
#
#   tools/run/sweep/shift_sweep.sh [BUILD_DIR] [OUT_DIR]
#
# For every trajectory in SEQUENCES ("name:start_s", seconds skipped after the groundtruth's first
# pose to leave out a static start) and every simulation seed in SEEDS, renders it with
# configs/sim/euroc_room.yaml (true td = 0; to the end of the groundtruth, or DURATION_S seconds when
# > 0; kept when already rendered). Then runs vio_run on it for every camera-stamp shift in
# SHIFTS_MS, every td mode in MODES and REPEATS times:
#   estimate  CONFIG as it is;
#   fixed     a derived config (written into OUT_DIR) in which the time offset is not estimated: the
#             initializer's td_mode is fixed and the estimator's estimate_td is false, so td stays at
#             its initial value 0 and a shifted run keeps a wrong td;
#   forced    as fixed, and the initializer's plausibility gates (translation and scale sigma,
#             accelerometer-bias magnitude) are opened so that it hands over what it finds, as a
#             system without temporal calibration would; this shows what the wrong td costs the
#             estimator rather than only that the initializer refuses it.
# Repeat r (0, 1, ...) adds r microseconds to the shift. That is the same problem to well below any
# estimator's accuracy, but the rounding differs, and a sliding-window estimator's discrete
# decisions (keyframes, outliers, landmark selection) let such differences grow: on rendered MH_01,
# two runs whose shifts differ by 1 us give ATEs up to 30 % apart. One run per shift therefore
# cannot resolve a 15 % ATE ratio; the ratio table compares means over seeds x repeats.
# At most JOBS vio_run run at once. Collects every run's summary.json into OUT_DIR/sweep.csv and
# prints a markdown table of the runs, then per sequence and mode the mean ATE per shift over
# seeds x repeats with ATE(+-100 ms) / ATE(0) of those means.
#
# MH_01_easy's groundtruth starts with hand-held shaking (0-19 s), then rests until ~43 s where the
# flight begins; the default starts it there. V1_01_easy rests for its first ~4.5 s.
#
# Environment (defaults in brackets): SEQUENCES [V1_01_easy:4 MH_01_easy:43], DURATION_S [0 = whole
# sequence], SHIFTS_MS [0 50 -50 100 -100], MODES [estimate fixed forced], SEEDS [1], REPEATS [1],
# JOBS [2], CONFIG [configs/euroc_mono.yaml], KEEP_RUNS [0; 1 reuses a run whose summary.json exists,
# e.g. to redo only the table]. Sequences render into OUT_DIR/sequences/<name>_s<seed>, runs into
# OUT_DIR/runs/<name>_s<seed>_<mode>_<shift>_r<repeat>. Columns: td_within_1ms_after_init_s counts
# from the first tracked state of the last segment; td_within_1ms_after_data_start_s adds the init
# time (runs without resets only).
set -euo pipefail
cd "$(dirname "$0")/../../.."
build=${1:-build}
out=${2:-out/sweep}
sequences=${SEQUENCES:-V1_01_easy:4 MH_01_easy:43}
duration=${DURATION_S:-0}
shifts=${SHIFTS_MS:-0 50 -50 100 -100}
modes=${MODES:-estimate fixed forced}
seeds=${SEEDS:-1}
repeats=${REPEATS:-1}
jobs=${JOBS:-2}
config=${CONFIG:-configs/euroc_mono.yaml}
keep_runs=${KEEP_RUNS:-0}
groundtruth=../shared/data/euroc_groundtruth

mkdir -p "$out/sequences" "$out/runs"

# Derived config with the time offset held at its initial value (0, as in sensor.yaml).
fixed_config="$out/config_td_fixed.yaml"
sed -e 's/^\(  td_mode: *\)estimate\b/\1fixed/' -e 's/^\(    estimate_td: *\)true\b/\1false/' "$config" > "$fixed_config"
if ! grep -q '^  td_mode: *fixed' "$fixed_config" || ! grep -q '^    estimate_td: *false' "$fixed_config"; then
  echo "cannot derive the fixed-td config from $config (keys initializer.td_mode / backend.estimator.estimate_td)" >&2
  exit 1
fi
forced_config="$out/config_td_fixed_forced.yaml"
sed -e '/^initializer:/,/^[a-z]/{s/^\(    max_translation_sigma_m: *\)[0-9.e-]*/\11.0/;s/^\(    max_scale_relative_sigma: *\)[0-9.e-]*/\11.0/;s/^\(    max_accel_bias: *\)[0-9.e-]*/\110.0/}' \
  "$fixed_config" > "$forced_config"
if ! grep -q '^    max_translation_sigma_m: *1.0' "$forced_config" || ! grep -q '^    max_scale_relative_sigma: *1.0' "$forced_config" ||
   ! grep -q '^    max_accel_bias: *10.0' "$forced_config"; then
  echo "cannot derive the forced config from $config (initializer.inertial gates)" >&2
  exit 1
fi

# Renders one sequence and seed unless already there; a lock lets parallel runs of it wait for one
# render.
render() {
  local name=$1 start=$2 seed=$3 root="$out/sequences/$1_s$3"
  (
    flock 9
    if [[ ! -f "$root/mav0/truth.yaml" ]]; then
      echo "rendering $name seed $seed (from $start s, duration $duration s; 0 = to the end) into $root" >&2
      rm -rf "$root.partial"
      "$build/tools/sim/vio_sim" --scenario configs/sim/euroc_room.yaml --trajectory "$groundtruth/$name.txt" \
        --start_s "$start" --duration_s "$duration" --td_ms 0 --seed "$seed" --out "$root.partial" \
        > "$out/render_${name}_s$seed.log" 2>&1 ||
        { echo "render of $name seed $seed failed, see $out/render_${name}_s$seed.log" >&2; exit 1; }
      mv "$root.partial" "$root"
    fi
  ) 9> "$root.lock"
}

# One vio_run: sequence entry, seed, shift (ms), td mode (estimate | fixed | forced), repeat.
run_one() {
  local entry=$1 seed=$2 shift_ms=$3 mode=$4 repeat=$5
  local name=${entry%%:*} start=${entry#*:}
  local dir="$out/runs/${name}_s${seed}_${mode}_${shift_ms}_r${repeat}" cfg=$config
  local run_shift_ms
  run_shift_ms=$(python3 -c "print(repr($shift_ms + $repeat * 1e-3))")
  case $mode in
    estimate) ;;
    fixed) cfg=$fixed_config ;;
    forced) cfg=$forced_config ;;
    *) echo "unknown td mode '$mode' (estimate | fixed | forced)" >&2; return 1 ;;
  esac
  if [[ $keep_runs == 1 && -f "$dir/summary.json" ]]; then return 0; fi
  render "$name" "$start" "$seed" || return 1
  rm -rf "$dir" && mkdir -p "$dir"
  local what="$name seed $seed shift $run_shift_ms ms td $mode"
  echo "$(date -u +%H:%M:%S) start $what" >&2
  if "$build/tools/run/vio_run" --dataset "$out/sequences/${name}_s$seed" --out "$dir" --config "$cfg" \
      --time_shift_ms "$run_shift_ms" > "$dir/stdout.log" 2> "$dir/vio_run.log"; then
    echo "$(date -u +%H:%M:%S) done  $what" >&2
  else
    echo "$(date -u +%H:%M:%S) FAILED $what (exit $?), see $dir/vio_run.log" >&2
  fi
}
export -f render run_one
export out build duration config fixed_config forced_config keep_runs groundtruth

# Job list: sequence-major so the first sequence finishes first.
for entry in $sequences; do
  for seed in $seeds; do
    for mode in $modes; do
      for s in $shifts; do
        for ((r = 0; r < repeats; ++r)); do echo "$entry $seed $s $mode $r"; done
      done
    done
  done
done | xargs -P "$jobs" -L 1 bash -c 'run_one "$@"' _ || echo "some jobs failed (see above); table of what exists:" >&2

python3 - "$out" "$sequences" "$shifts" "$modes" "$seeds" "$repeats" <<'EOF'
import csv, json, os, statistics, sys
sys.path.insert(0, "tools/run")
from run_summary import get
out, sequences, shifts, modes, seeds = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split(), sys.argv[5].split()
repeats = int(sys.argv[6])
columns = ["sequence", "seed", "repeat", "shift_ms", "td_mode", "initialized", "init_data_s", "resets", "segments",
           "ate_rmse_m", "td_err_ms", "td_within_1ms_after_init_s", "td_within_1ms_after_data_start_s",
           "rot_err_deg", "trans_err_cm",
           "x_real_time", "status"]
rows = []
def runs():
    for entry in sequences:
        for seed in seeds:
            for mode in modes:
                for s in shifts:
                    for r in range(repeats):
                        yield entry.split(":")[0], seed, mode, s, r
for name, seed, mode, s, repeat in runs():
    path = os.path.join(out, "runs", f"{name}_s{seed}_{mode}_{s}_r{repeat}", "summary.json")
    row = dict.fromkeys(columns)
    row.update(sequence=name, seed=int(seed), repeat=repeat, shift_ms=float(s), td_mode=mode)
    if not os.path.exists(path):
        row["status"] = "no summary.json"
        rows.append(row)
        continue
    j = json.load(open(path))
    trans = get(j, "calibration_error", "translation_m")
    row.update(initialized=get(j, "init", "initialized"), init_data_s=get(j, "init", "data_time_s"),
               resets=j.get("resets"), segments=j.get("segments"),
               ate_rmse_m=get(j, "evaluation", "ate_rmse_m"),
               td_err_ms=get(j, "calibration_error", "td_ms"),
               td_within_1ms_after_init_s=get(j, "calibration_error", "td_within_1ms_after_s"),
               rot_err_deg=get(j, "calibration_error", "rotation_deg"),
               trans_err_cm=None if trans is None else 100.0 * trans,
               x_real_time=get(j, "speed", "x_real_time"),
               status=get(j, "evaluation", "error") or "ok")
    if row["init_data_s"] is not None and row["td_within_1ms_after_init_s"] is not None and row["resets"] == 0:
        row["td_within_1ms_after_data_start_s"] = row["init_data_s"] + row["td_within_1ms_after_init_s"]
    if not row["initialized"]:
        row["status"] = "not initialized (last: {})".format(get(j, "init", "last_message") or get(j, "init", "last_reason"))
    rows.append(row)
with open(os.path.join(out, "sweep.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=columns)
    w.writeheader()
    w.writerows(rows)
def fmt(v, f="{:.3f}"):
    if v is None:
        return "-"
    return ("yes" if v else "no") if isinstance(v, bool) else f.format(v)
print("| sequence | seed | repeat | shift ms | td | init | init s | resets | ATE m | td err ms | td<1ms after init s | td<1ms from start s | rot deg | trans cm | x RT | status |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print("| {} | {} | {} | {:+.0f} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |".format(
        r["sequence"], r["seed"], r["repeat"], r["shift_ms"], r["td_mode"], fmt(r["initialized"]), fmt(r["init_data_s"], "{:.1f}"),
        fmt(r["resets"], "{}"), fmt(r["ate_rmse_m"], "{:.4f}"), fmt(r["td_err_ms"], "{:.2f}"),
        fmt(r["td_within_1ms_after_init_s"], "{:.1f}"), fmt(r["td_within_1ms_after_data_start_s"], "{:.1f}"),
        fmt(r["rot_err_deg"], "{:.3f}"),
        fmt(r["trans_err_cm"], "{:.2f}"), fmt(r["x_real_time"], "{:.2f}"), r["status"].replace("|", "\\|")))
print()
shift_values = [float(s) for s in shifts]
print("Mean ATE (m) over seeds x repeats (n runs with an ATE, min-max):")
print()
print("| sequence | td | " + " | ".join("{:+.0f} ms".format(v) for v in shift_values) + " | ATE(+100)/ATE(0) | ATE(-100)/ATE(0) |")
print("|---|---|" + "---|" * (len(shift_values) + 2))
for entry in sequences:
    name = entry.split(":")[0]
    for mode in modes:
        mean = {}
        cells = []
        for v in shift_values:
            ate = [r["ate_rmse_m"] for r in rows if r["sequence"] == name and r["td_mode"] == mode and
                   r["shift_ms"] == v and r["ate_rmse_m"] is not None]
            mean[v] = statistics.mean(ate) if ate else None
            cells.append("{:.4f} (n={}, {:.4f}-{:.4f})".format(mean[v], len(ate), min(ate), max(ate)) if ate else "-")
        ratio = lambda v: "-" if mean.get(0.0) is None or mean.get(v) is None else "{:.3f}".format(mean[v] / mean[0.0])
        print("| {} | {} | {} | {} | {} |".format(name, mode, " | ".join(cells), ratio(100.0), ratio(-100.0)))
EOF
