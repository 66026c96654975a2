# Snakemake profile for a Slurm cluster: tools/batch/vio_batch SPEC --out DIR --profile slurm
# Every render and job is one sbatch job of one core; the output folder must be on a file system
# the nodes share. Set slurm_partition / slurm_account in default-resources for a real cluster.
executor: slurm
jobs: 8                      # jobs queued at once
latency-wait: 30             # s to wait for outputs to appear on a shared file system
slurm-no-account: true       # a cluster with accounts: remove this and set slurm_account below
slurm-status-command: squeue # needs no slurmdbd (sacct does)
default-resources:
  cpus_per_task: 1
  mem_mb: 2000
  runtime: 60                # minutes
