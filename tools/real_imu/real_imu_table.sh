#!/usr/bin/env bash
# Real-IMU benchmark (issue 12): the pipeline on hybrids whose IMU is the real EuRoC IMU and whose
# images are rendered along the real groundtruth, next to the same motions with the simulated IMU.
#
#   tools/real_imu/real_imu_table.sh [BUILD_DIR] [OUT_DIR]
#
# Renders (once; kept in SEQUENCES_DIR) the sequences tools/real_imu/sequences.sh defines: V1_01
# (whole) and V1_02 (39 s) with the real IMU (V1_0x_real, the motion fused with it) and with the
# simulated one (V1_0x_sim).
# A real-IMU hybrid is written on the IMU's clock (vio/sim/recorded_imu.h: the groundtruth is ~1.0 ms
# late against the gyro and is moved onto the IMU clock), so truth.yaml's td is the true one.
# Then, one job at a time under `nice`: vio_run at camera-stamp shifts SHIFTS_MS with no prior on
# extrinsics or td and no wall-clock cap on the solves (--max_solver_time_s 0: the machine's load
# cannot change a figure; repeat r adds r microseconds to the shift: one run's ATE varies by 20-30 %
# with rounding, see tools/run/sweep/shift_sweep.sh), and vio_init_bench from the platform's motion start
# every START_EVERY_S s with a WINDOW_S window at the shifts of SHIFTS_MS. Prints the vio_run table
# per sequence and shift with means over shifts, and the initializer table per sequence
# (tools/init_bench/bench_table.py).
#
# A run's success needs the extrinsic translation within MAX_TRANS_ERR_M: 0.1 m, not vio_init_bench's
# 0.05 m, set when the hybrids were rendered along the groundtruth alone and the camera position the
# data supported lay about 5 cm from the rendered T_b_c (on the fused hybrids vio_run lands within
# 1 cm, the initializer's median within 2.3 cm); kept so that the success rates compare.
#
# With OV_PEER_DIR (the OpenVINS peer harness, ../shared/peers/openvins) and OV_WORK (its build), also
# OpenVINS at shift 0 on every sequence (run.sh variant A: the true extrinsic and intrinsics as prior,
# td prior 0, online calibration), scored by vio_eval like vio_run, and a side-by-side table.
#
# Environment (defaults in brackets): SEQUENCES_DIR [OUT_DIR/sequences], SEQUENCES [V1_01_real
# V1_01_sim V1_02_real V1_02_sim], SHIFTS_MS [0 100 -100], REPEATS [1], START_EVERY_S [4],
# WINDOW_S [10], CONFIG [configs/euroc_mono.yaml], KEEP_RUNS [0; 1 reuses a run whose summary exists],
# SKIP_INIT_BENCH [0], MAX_TRANS_ERR_M [0.1], OV_PEER_DIR [unset: no OpenVINS], OV_WORK.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${2:-out/real_imu}
sequences_dir=${SEQUENCES_DIR:-$out/sequences}
sequences=${SEQUENCES:-V1_01_real V1_01_sim V1_02_real V1_02_sim}
shifts=${SHIFTS_MS:-0 100 -100}
repeats=${REPEATS:-1}
start_every=${START_EVERY_S:-4}
window=${WINDOW_S:-10}
config=${CONFIG:-configs/euroc_mono.yaml}
keep_runs=${KEEP_RUNS:-0}
skip_init_bench=${SKIP_INIT_BENCH:-0}
max_trans_err=${MAX_TRANS_ERR_M:-0.1}
mkdir -p "$sequences_dir" "$out/runs" "$out/init"

# shellcheck source=tools/real_imu/sequences.sh
source tools/real_imu/sequences.sh
for name in $sequences; do
  ensure_rendered "$build" "$sequences_dir" "$name"
done

for name in $sequences; do
  for s in $shifts; do
    for ((r = 0; r < repeats; ++r)); do
      dir=$out/runs/${name}_${s}_r$r
      [[ $keep_runs == 1 && -f $dir/summary.json ]] && continue
      run_shift=$(python3 -c "print(repr($s + $r * 1e-3))")
      rm -rf "$dir" && mkdir -p "$dir"
      echo "$(date -u +%H:%M:%S) vio_run $name shift $run_shift ms" >&2
      nice -n 5 "$build/tools/run/vio_run" --dataset "$sequences_dir/$name" --out "$dir" --config "$config" \
        --time_shift_ms "$run_shift" --max_solver_time_s 0 > "$dir/stdout.log" 2> "$dir/vio_run.log" ||
        echo "vio_run $name $run_shift failed, see $dir/vio_run.log" >&2
    done
  done
done

if [[ $skip_init_bench != 1 ]]; then
  for name in $sequences; do
    dir=$out/init/$name
    [[ $keep_runs == 1 && -f $dir/summary.json ]] && continue
    first=$(python3 tools/real_imu/real_imu_table.py motion_start "$sequences_dir/$name")
    echo "$(date -u +%H:%M:%S) vio_init_bench $name from $first s" >&2
    nice -n 5 "$build/tools/init_bench/vio_init_bench" --dataset "$sequences_dir/$name" \
      --time_shifts_ms "$(echo $shifts | tr ' ' ',')" --first_start_s "$first" --start_every_s "$start_every" \
      --window_s "$window" --max_trans_err_m "$max_trans_err" --config "$config" --out "$dir" \
      > "$out/init/$name.log" 2>&1 ||
      echo "vio_init_bench $name failed, see $out/init/$name.log" >&2
  done
fi

# run.sh finds the peer's build (OV_WORK) itself and says in its log when there is none.
if [[ -n "${OV_PEER_DIR:-}" ]]; then
  for name in $sequences; do
    dir=$out/openvins/$name
    [[ $keep_runs == 1 && -f $dir/ate.json ]] && continue
    rm -rf "$dir"
    echo "$(date -u +%H:%M:%S) OpenVINS $name shift 0 ms" >&2
    nice -n 5 "$OV_PEER_DIR/run.sh" "$sequences_dir/$name" "$dir" A > "$out/openvins_$name.log" 2>&1 ||
      { echo "OpenVINS $name failed, see $out/openvins_$name.log" >&2; continue; }
    "$build/tools/eval/vio_eval" --groundtruth "$sequences_dir/$name/mav0/state_groundtruth_estimate0/data.csv" \
      --estimate "$dir/trajectory.tum" --align se3 --json "$dir/ate.json" > /dev/null 2>> "$out/openvins_$name.log" ||
      echo "vio_eval of OpenVINS on $name failed, see $out/openvins_$name.log" >&2
  done
fi

python3 tools/real_imu/real_imu_table.py runs "$out" "$sequences_dir" "$sequences" "$shifts" "$repeats"
if [[ $skip_init_bench != 1 ]]; then
  for name in $sequences; do
    echo
    echo "vio_init_bench $name (starts every $start_every s from the motion start, $window s window):"
    echo
    python3 tools/init_bench/bench_table.py "$out/init/$name/summary.json" "$out/init/$name/runs.csv" || true
  done
fi
