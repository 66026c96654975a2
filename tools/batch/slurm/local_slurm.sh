#!/usr/bin/env bash
# Cluster path on one machine (not CI): installs Debian's slurm-wlm and munge, starts munged,
# slurmctld and slurmd as a single-node cluster (no slurmdbd: the Snakemake plugin polls job states
# with squeue, tools/batch/profiles/slurm), runs a batch spec through --profile slurm, and stops
# the daemons it started.
#
#   tools/batch/slurm/local_slurm.sh SPEC.yaml OUT_DIR [LOCAL_OUT_DIR]
#
# With LOCAL_OUT_DIR (a finished local run of the same spec) it compares the two runs.csv files,
# wall-clock columns aside. Needs root. Writes /etc/slurm/slurm.conf (the previous one is kept as
# slurm.conf.before-vio) and logs into OUT_DIR/slurm/.
set -euo pipefail
spec=$(realpath "$1") out=$(realpath -m "$2") local_out=${3:+$(realpath "$3")}
cd "$(dirname "$0")/../../.."
[ "$(id -u)" -eq 0 ] || { echo "local_slurm.sh: needs root (installs packages, starts daemons)" >&2; exit 1; }

scripts/install_debian_packages.sh slurm-wlm munge

logs=$(mkdir -p "$out/slurm" && cd "$out/slurm" && pwd)
host=$(hostname -s)
cpus=$(nproc)
memory_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
[ -f /etc/slurm/slurm.conf ] && [ ! -f /etc/slurm/slurm.conf.before-vio ] && cp /etc/slurm/slurm.conf /etc/slurm/slurm.conf.before-vio
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /run/munge /var/log/munge /var/lib/munge
# No cgroups in a container: Linux process tracking, no task binding, no accounting.
cat > /etc/slurm/slurm.conf <<EOF
ClusterName=vio
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=$logs/slurmctld.pid
SlurmdPidFile=$logs/slurmd.pid
SlurmctldLogFile=$logs/slurmctld.log
SlurmdLogFile=$logs/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MpiDefault=none
ReturnToService=2
MinJobAge=300
NodeName=$host CPUs=$cpus RealMemory=$memory_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

[ -s /etc/munge/munge.key ] || { mkdir -p /etc/munge; dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null; }
chown -R munge:munge /etc/munge /run/munge /var/log/munge /var/lib/munge
chmod 0400 /etc/munge/munge.key
started=()
stop() {
  for pidfile in "${started[@]}"; do
    [ -f "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null || true
  done
}
trap stop EXIT
if ! munge -n >/dev/null 2>&1; then
  su -s /bin/sh munge -c "/usr/sbin/munged --pid-file=/run/munge/vio_munged.pid"
  started+=(/run/munge/vio_munged.pid)
fi
slurmctld
started+=("$logs/slurmctld.pid")
slurmd
started+=("$logs/slurmd.pid")
for _ in $(seq 30); do
  sinfo -h -o %T 2>/dev/null | grep -qE "^idle" && break
  sleep 1
done
sinfo
srun -N1 -n1 hostname > /dev/null || { echo "local_slurm.sh: srun does not work; see $logs" >&2; exit 1; }

set +e
tools/batch/vio_batch "$spec" --out "$out" --profile slurm
status=$?
set -e
echo "vio_batch through Slurm: exit status $status; sacct is off, jobs seen by the controller:" >&2
grep -c "sched: Allocate JobId" "$logs/slurmctld.log" >&2 || true

if [ -n "$local_out" ]; then
  .venv/batch/bin/python - "$out/runs.csv" "$local_out/runs.csv" <<'PY'
import csv, sys
sys.path.insert(0, "tools/batch")
import report
def rows(path):
    with open(path, encoding="utf-8") as f:
        return [{k: v for k, v in r.items() if k not in report.WALL_CLOCK_COLUMNS} for r in csv.DictReader(f)]
slurm, local = rows(sys.argv[1]), rows(sys.argv[2])
differ = [(a["job"], k) for a, b in zip(slurm, local) for k in a if a[k] != b[k] and k != "log"]
print(f"runs.csv through Slurm vs local: {len(slurm)} vs {len(local)} rows, {len(differ)} differing cells")
for job, column in differ[:20]:
    print(f"  {job}: {column}")
sys.exit(1 if differ or len(slurm) != len(local) else 0)
PY
fi
exit $status
