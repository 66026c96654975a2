# Pipeline config for batches and benchmarks whose figures must not depend on machine load: the code
# defaults (= configs/euroc_mono.yaml) without the estimator's wall-clock cap per solve (0.1 s there).
# Jobs running side by side on a loaded machine hit the 0.1 s cap and then give other estimates (on a
# 2-core machine under load, two runs of one vio_run job: ATE 0.0050 vs 0.0051 m); without it a run
# is bit-identical to any other run of the same binary on the same data (README, "Reproducible
# runs"), and a solve takes as long as its iterations need. Keys omitted here keep their defaults.
backend:
  estimator:
    max_solver_time_s: 0.0
