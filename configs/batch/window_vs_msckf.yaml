# The two backends side by side (issue 13): the sliding window and the MSCKF on the same rendered
# V1_01- and MH_01-motion sequences (realistic rendering, true td 0), 3 noise seeds each,
# camera-stamp shifts 0 and +-100 ms, monocular cam0, no prior on extrinsics or td (both start
# from the same staged initializer). The solver's wall-clock cap is off (uncapped_solver.yaml) so
# that the window's figures do not depend on the machine's load; the MSCKF has no cap.
#   tools/batch/vio_batch configs/batch/window_vs_msckf.yaml --out out/window_vs_msckf --cores 2
# 6 renders and 36 vio_run jobs; report.html has the ATE-vs-shift plot per backend.

datasets:
  - scenario: ../sim/euroc_room_realistic.yaml
    name: V1_01
    trajectory: ../../../shared/data/euroc_groundtruth/V1_01_easy.txt
    start_s: 4
    duration_s: 20
    td_ms: 0
    seeds: [1, 2, 3]
  - scenario: ../sim/euroc_room_realistic.yaml
    name: MH_01
    trajectory: ../../../shared/data/euroc_groundtruth/MH_01_easy.txt
    start_s: 43
    duration_s: 20
    td_ms: 0
    seeds: [1, 2, 3]

shifts_ms: [-100, 0, 100]
modes: [run]
backends: [window, msckf]
configs: [uncapped_solver.yaml]
