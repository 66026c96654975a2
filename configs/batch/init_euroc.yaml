# Initializer table over camera-stamp shifts on rendered EuRoC-motion sequences (what
# tools/init_bench/euroc_table.sh printed): the initializer alone (vio_init_bench) from a start
# every 5 s of 30 s renders of V1_01, V2_01 and V1_02 motion (true td 0, seed 1).
#   tools/batch/vio_batch configs/batch/init_euroc.yaml --out out/init_euroc
# tables/init_by_shift.md: success with its 95 % interval, medians of the errors, failures by reason.
# Keys: see configs/batch/default.yaml.
datasets:
  - scenario: ../sim/euroc_room.yaml
    trajectory: ../../../shared/data/euroc_groundtruth/V1_01_easy.txt
    start_s: 4
    duration_s: 30
  - scenario: ../sim/euroc_room.yaml
    trajectory: ../../../shared/data/euroc_groundtruth/V2_01_easy.txt
    start_s: 3
    duration_s: 30
  - scenario: ../sim/euroc_room.yaml
    trajectory: ../../../shared/data/euroc_groundtruth/V1_02_medium.txt
    start_s: 3
    duration_s: 30
shifts_ms: [-200, -100, -50, 0, 50, 100, 200]
modes: [init]
init:
  start_every_s: 5
  window_s: 10
