# Pipeline config for batches whose figures must not depend on machine load: the code defaults
# (= configs/euroc_mono.yaml) except the estimator's wall-clock cap per solve, raised from 0.1 s to
# 10 s. Jobs running side by side on a loaded machine hit the 0.1 s cap and then give other
# estimates (on a 2-core machine under load, two runs of one vio_run job: ATE 0.0050 vs 0.0051 m;
# with this config equal to 1e-11 m). Keys omitted here keep their defaults.
backend:
  estimator:
    max_solver_time_s: 10.0
