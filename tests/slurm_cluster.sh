#!/usr/bin/env bash
# A real one-node SLURM cluster on this machine, for the workflow test: start | stop.
#   tests/slurm_cluster.sh start   # installs slurm-wlm and munge (Debian) if missing, starts them
#   tests/slurm_cluster.sh stop
# Needs root (the daemons run as root, without cgroups or systemd). State, spool, logs and pid
# files live in target/slurm; the config must be /etc/slurm/slurm.conf, where srun inside a
# job finds it.
set -euo pipefail
cd "$(dirname "$0")/.."
state="$PWD/target/slurm"

start() {
  if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
  fi
  mkdir -p "$state"/{spool,ctld,log} /etc/slurm /run/munge
  [ -f /etc/munge/munge.key ] || { mungekey --create >/dev/null 2>&1 || create-munge-key -f; }
  pgrep -x munged >/dev/null || munged --force >/dev/null 2>&1
  munge -n | unmunge >/dev/null
  local host cpus memory
  host=$(hostname -s)
  cpus=$(nproc)
  memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
  cat > /etc/slurm/slurm.conf <<CONF
ClusterName=bhf
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  slurmctld
  slurmd
  for _ in $(seq 60); do
    if sinfo -h -o %t 2>/dev/null | grep -qx idle; then
      echo "slurm: node $host idle ($cpus CPUs, $memory MB)"
      return 0
    fi
    sleep 1
  done
  echo "slurm: the node did not come up; see $state/log" >&2
  exit 1
}

stop() {
  for daemon in slurmd slurmctld; do
    if [ -f "$state/$daemon.pid" ]; then
      kill "$(cat "$state/$daemon.pid")" 2>/dev/null || true
      rm -f "$state/$daemon.pid"
    fi
  done
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) echo "usage: $0 start|stop" >&2; exit 2 ;;
esac
