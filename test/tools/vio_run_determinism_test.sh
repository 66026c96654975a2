#!/usr/bin/env bash
# vio_run_determinism_test.sh VIO_SIM VIO_RUN SCENARIO CONFIG
#
# Renders 12 s of Huang et al.'s circle and runs vio_run on it twice in separate processes that
# differ in everything that must not change the result: the image prefetch thread (4 images ahead
# vs decoding on the pipeline's thread) and the heap layout (malloc's mmap threshold). CONFIG has no
# wall-clock cap on the solver, so the machine's load cannot change the result either; the second
# run gets the same from the code defaults and --max_solver_time_s 0 instead (CONFIG is the defaults
# with that one key), so the flag must do what the key does. The trajectories and calibrations must
# be byte-identical. Then the staged frontend: one thread with
# --frontend_prediction_lag 12 against two threads (--pipeline_threads 2, which sets lag 12: the
# frontends of frames k+1 .. k+12 on their own thread while the estimator takes frame k), likewise
# byte-identical.
set -euo pipefail
sim=$1 run=$2 scenario=$3 config=$4
work=$(mktemp -d "${TMPDIR:-/tmp}/vio_run_determinism.XXXXXX")
trap 'rm -rf "$work"' EXIT

"$sim" --scenario "$scenario" --out "$work/sequence" --duration_s 12 --td_ms 30 --logtostderr=1 \
  2> "$work/sim.log" || { tail -n 20 "$work/sim.log"; exit 1; }
GLIBC_TUNABLES=glibc.malloc.mmap_threshold=65536 "$run" --dataset "$work/sequence" --out "$work/a" \
  --config "$config" --prefetch_images 4 > /dev/null 2> "$work/a.log" || { tail -n 40 "$work/a.log"; exit 1; }
GLIBC_TUNABLES=glibc.malloc.mmap_threshold=4096 "$run" --dataset "$work/sequence" --out "$work/b" \
  --max_solver_time_s 0 --prefetch_images 0 > /dev/null 2> "$work/b.log" || { tail -n 40 "$work/b.log"; exit 1; }

tracked=$(($(wc -l < "$work/a/trajectory.tum") - 1))
[ "$tracked" -gt 50 ] || { echo "only $tracked estimates: nothing to compare"; exit 1; }
for file in trajectory.csv trajectory.tum calibration.csv; do
  cmp "$work/a/$file" "$work/b/$file" || { echo "$file differs between the two runs"; exit 1; }
done
GLIBC_TUNABLES=glibc.malloc.mmap_threshold=65536 "$run" --dataset "$work/sequence" --out "$work/c" \
  --config "$config" --prefetch_images 0 --frontend_prediction_lag 12 > /dev/null 2> "$work/c.log" ||
  { tail -n 40 "$work/c.log"; exit 1; }
GLIBC_TUNABLES=glibc.malloc.mmap_threshold=4096 "$run" --dataset "$work/sequence" --out "$work/d" \
  --config "$config" --prefetch_images 4 --pipeline_threads 2 > /dev/null 2> "$work/d.log" ||
  { tail -n 40 "$work/d.log"; exit 1; }
staged=$(($(wc -l < "$work/c/trajectory.tum") - 1))
[ "$staged" -gt 50 ] || { echo "only $staged estimates with the lag: nothing to compare"; exit 1; }
for file in trajectory.csv trajectory.tum calibration.csv; do
  cmp "$work/c/$file" "$work/d/$file" || { echo "$file differs between one thread and two (lag 12)"; exit 1; }
done
echo "$tracked estimates, trajectory and calibration byte-identical; with the lag, one thread and two too"
