# Default batch of tools/batch/vio_batch, documenting every key of a batch spec:
#   tools/batch/vio_batch configs/batch/default.yaml --out out/batch [--cores N] [--profile slurm]
#
# Rendered V1_01- and MH_01-motion sequences (configs/sim/euroc_room.yaml, true td 0), 3 noise seeds
# each, camera-stamp shifts -100 to +100 ms in steps of 20 ms, the whole pipeline (vio_run) and the
# initializer alone (vio_init_bench): 6 renders and 132 jobs.
#
# Every key is optional unless marked "required"; the value after "default" is what an absent key
# means. Unknown keys are errors naming the line. Relative paths are resolved against the folder of
# this file. Shifting the camera stamps by +X ms changes the true td by -X ms (vio/core/time.h); the
# shift is applied on the fly (--time_shift_ms), no sequence is copied.

datasets:                    # required, a list; each entry has either path or scenario
  # - path: /data/V1_01_easy # an EuRoC ASL folder (holding mav0/); runs.csv names it as given here
  - scenario: ../sim/euroc_room.yaml  # rendered by vio_sim first, once per seed
    name: V1_01              # default: the trajectory's (else the scenario's) file stem
    trajectory: ../../../shared/data/euroc_groundtruth/V1_01_easy.txt  # default: the scenario's
    start_s: 4               # default: the scenario's; V1_01 rests for its first ~4.5 s
    duration_s: 20           # default: the scenario's
    td_ms: 0                 # default: the scenario's true time offset of cam0
    seeds: [1, 2, 3]         # default [1]; vio_sim --seed (noise, landmarks, texture)
  - scenario: ../sim/euroc_room.yaml
    name: MH_01
    trajectory: ../../../shared/data/euroc_groundtruth/MH_01_easy.txt
    start_s: 43              # MH_01 shakes by hand, then rests until ~43 s
    duration_s: 20
    seeds: [1, 2, 3]

shifts_ms: {from: -100, to: 100, step: 20}  # default [0]; a list ([-100, 0, 100]) or a range
repeats: 1                   # default 1; repeat r adds r microseconds to the shift: the same problem
                             # with other rounding (one run's ATE varies by up to 30 % with that alone)
modes: [run, init]           # default [run]; run = vio_run, init = vio_init_bench
backends: [window]           # default [window]; window (the sliding-window estimator) and/or msckf
configs: [../euroc_mono.yaml]  # default [configs/euroc_mono.yaml]; one set of jobs per pipeline config

init:                        # vio_init_bench (mode init)
  start_every_s: 4           # default 2; a start every this many seconds while window_s remains
  window_s: 10               # default 10; data allowed per start (s)

run:                         # vio_run (mode run)
  max_seconds: 0             # default 0 = the whole sequence; else stop after this much camera data
