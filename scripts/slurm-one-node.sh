#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying `flocsim sweep run --slurm` without a
# cluster: munged, slurmctld and slurmd from Debian's packages (munge, slurm-wlm), this host as
# both controller and compute node, no accounting, no systemd, every file under DIR.
#
#   bash scripts/slurm-one-node.sh start DIR   # start the daemons, wait for the node to be idle
#   export SLURM_CONF=DIR/slurm.conf          # then sbatch, sinfo, flocsim sweep run --slurm
#   bash scripts/slurm-one-node.sh stop DIR    # stop them (by their pid files)
#
# Needs root (slurmd starts jobs as their users). Exit status of start: 0 the node is idle;
# 77 Slurm cannot start here, with the reason on stderr (what is missing, or the daemon's log).
# Ports: SLURM_ONE_NODE_PORT (default 16817) for slurmctld, the next one for slurmd.
set -euo pipefail

action=${1:-}
dir=${2:-}
if [ -z "$action" ] || [ -z "$dir" ]; then
  echo "usage: $0 start|stop DIR" >&2
  exit 2
fi
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
port=${SLURM_ONE_NODE_PORT:-16817}

cannot_start() {
  echo "slurm-one-node: Slurm cannot start here: $*" >&2
  exit 77
}

stop_daemons() {
  # slurmd first (it reports to slurmctld), munged last (both authenticate through it).
  for name in slurmd slurmctld munged; do
    local pidfile="$dir/run/$name.pid"
    [ -f "$pidfile" ] || continue
    local pid
    pid=$(cat "$pidfile")
    if kill "$pid" 2>/dev/null; then
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$pidfile"
  done
}

show_log() {
  local f="$dir/log/$1.log"
  [ -f "$f" ] && { echo "--- last lines of $f:" >&2; tail -n 15 "$f" >&2; }
  return 0
}

if [ "$action" = stop ]; then
  stop_daemons
  echo "slurm-one-node: stopped (files kept in $dir)"
  exit 0
fi
[ "$action" = start ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }

[ "$(id -u)" -eq 0 ] || cannot_start "not root (slurmd must run as root to start jobs)"
for tool in munged slurmctld slurmd sbatch sinfo scontrol; do
  command -v "$tool" > /dev/null ||
    cannot_start "$tool is not installed (Debian packages munge and slurm-wlm; scripts/install-deps.sh)"
done
host=$(hostname -s)
[ -n "$host" ] || cannot_start "hostname -s is empty"

stop_daemons  # leftovers of an earlier start in this DIR
mkdir -p "$dir"/{munge,state,spool,log,run}
chmod 700 "$dir/munge"

# munge: a fresh key, its socket under DIR; Slurm finds the socket through AuthInfo.
key="$dir/munge/munge.key"
[ -f "$key" ] || { dd if=/dev/urandom of="$key" bs=1024 count=1 status=none; chmod 400 "$key"; }
socket="$dir/munge/munge.socket"
munged --force --key-file="$key" --socket="$socket" --pid-file="$dir/run/munged.pid" \
       --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munge.seed" ||
  { show_log munged; cannot_start "munged did not start"; }

node_line=$(slurmd -C | grep '^NodeName=') || cannot_start "slurmd -C does not describe this host"
cat > "$dir/slurm.conf" <<EOF
# One-node cluster written by scripts/slurm-one-node.sh: this host is controller and node.
ClusterName=flocsim-one-node
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmdTimeout=30
$node_line State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$dir/slurm.conf"

slurmctld -f "$SLURM_CONF" || { show_log slurmctld; stop_daemons; cannot_start "slurmctld did not start"; }
slurmd -f "$SLURM_CONF" || { show_log slurmd; stop_daemons; cannot_start "slurmd did not start"; }

state=""
for _ in $(seq 150); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
if [ "$state" != idle ]; then
  show_log slurmctld
  show_log slurmd
  stop_daemons
  cannot_start "the node did not become idle within 30 s (state: ${state:-none})"
fi
echo "slurm-one-node: node $host idle, partition local; export SLURM_CONF=$SLURM_CONF"
