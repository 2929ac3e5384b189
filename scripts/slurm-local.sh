#!/bin/sh
# A single-node Slurm cluster on this machine, for the sweep tests (docs/sweep.md): munged,
# slurmctld and slurmd started directly (no systemd), configured in DIR, on ports of their own.
#   slurm-local.sh start DIR    configure and start; waits until the node is idle; prints
#                               "export SLURM_CONF=DIR/slurm.conf" (the clients sbatch, squeue,
#                               scancel need it)
#   slurm-local.sh stop DIR     stops the daemons started in DIR (by their pid files)
# Needs Debian's slurm-wlm and munge (scripts/install-deps.sh --with-slurm) and root (slurmd runs
# the jobs as their users). proctrack/linuxproc and task/none: no cgroups needed.
# DIR's path must be short (a unix socket path is at most 107 bytes).
set -eu
cmd=${1:-} dir=${2:-}
[ -n "$cmd" ] && [ -n "$dir" ] || { sed -n '2,11p' "$0"; exit 2; }
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
PORT_CTLD=${SLURM_LOCAL_PORT:-16817}
PORT_D=$((PORT_CTLD + 1))

stop_pidfile() {  # $1: pid file of a daemon we started
  [ -f "$1" ] || return 0
  pid=$(cat "$1")
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    i=0
    while kill -0 "$pid" 2>/dev/null && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
    kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$1"
}

case "$cmd" in
  start)
    for t in munged mungekey slurmctld slurmd sbatch sinfo; do
      command -v $t > /dev/null 2>&1 || [ -x /usr/sbin/$t ] || {
        echo "slurm-local: $t not found: install slurm-wlm and munge (bash scripts/install-deps.sh --with-slurm)" >&2; exit 1; }
    done
    [ "$(id -u)" -eq 0 ] || { echo "slurm-local: slurmd must run as root to start jobs" >&2; exit 1; }
    PATH=/usr/sbin:$PATH
    host=$(hostname -s)
    cpus=$(nproc)
    mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
    chmod 700 "$dir/munge"
    [ -f "$dir/munge/munge.key" ] || mungekey -c -k "$dir/munge/munge.key" -b 1024
    chmod 600 "$dir/munge/munge.key"
    sock=$dir/munge/munge.socket.2
    cat > "$dir/slurm.conf" <<CONF
# written by scripts/slurm-local.sh: a one-node test cluster
ClusterName=ddalocal
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$PORT_CTLD
SlurmdPort=$PORT_D
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmdTimeout=60
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    munged --key-file="$dir/munge/munge.key" --socket="$sock" --pid-file="$dir/munged.pid" \
      --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" --force
    export SLURM_CONF="$dir/slurm.conf"
    slurmctld -f "$SLURM_CONF" -c -i
    slurmd -f "$SLURM_CONF" -N "$host"
    i=0
    until [ "$(sinfo -h -o %T 2>/dev/null | head -n 1)" = idle ]; do
      i=$((i + 1))
      if [ $i -gt 300 ]; then
        echo "slurm-local: the node did not come up idle in 30 s (state: $(sinfo -h -o %T 2>&1 | head -n 1)); logs in $dir/log" >&2
        exit 1
      fi
      sleep 0.1
    done
    echo "export SLURM_CONF=$dir/slurm.conf"
    ;;
  stop)
    stop_pidfile "$dir/slurmd.pid"
    stop_pidfile "$dir/slurmctld.pid"
    stop_pidfile "$dir/munged.pid"
    ;;
  *)
    echo "slurm-local: expected start DIR or stop DIR" >&2
    exit 2
    ;;
esac
