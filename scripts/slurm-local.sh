#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for trying sbatch scripts and for the test
# optimiser/tests/slurm.rs. Everything (munge key, slurm.conf, state, spool, logs, pid files)
# lives in DIR; no system file is read or written, so it runs beside a real Slurm.
#
#   scripts/slurm-local.sh start DIR   # munged, slurmctld and slurmd; waits for the node
#   export SLURM_CONF=DIR/slurm.conf   # then sbatch, srun, sinfo, squeue use this cluster
#   scripts/slurm-local.sh stop DIR    # cancels its jobs, stops the daemons
#
# Needs Debian's slurm-wlm and munge (scripts/setup.sh --tests installs them). The daemons
# run as the calling user (SlurmUser and SlurmdUser), root or not; a non-root slurmd can
# start jobs of its own user only. SLURM_LOCAL_CPUS sets the node's CPUs (default: nproc);
# more than the machine has are accepted (config_overrides), so two ranks fit on one core.
# No cgroups (proctrack/linuxproc, task/none), no accounting, no memory limits: a cluster
# to test on, not to share.
set -euo pipefail
PATH=$PATH:/usr/sbin:/sbin

usage() {
  echo "usage: $0 start|stop DIR" >&2
  exit 2
}
[ $# -eq 2 ] || usage
cmd=$1
dir=$2

# A TCP port nobody listens on (the connection is refused), from a range above the
# usual ephemeral ones so two clusters (two test runs) hardly ever pick the same.
free_port() {
  local p
  for _ in $(seq 50); do
    p=$((20000 + RANDOM % 10000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$p"
      return
    fi
  done
  echo "slurm-local: no free TCP port found in 20000..29999" >&2
  exit 1
}

logs() {
  for f in "$dir"/log/*.log; do
    [ -f "$f" ] && { echo "--- $f"; tail -n 30 "$f"; }
  done >&2
}

start() {
  for p in munged slurmctld slurmd sbatch; do
    command -v $p >/dev/null || {
      echo "slurm-local: $p not found: install slurm-wlm and munge (scripts/setup.sh --tests)" >&2
      exit 1
    }
  done
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  local pid
  pid=$(cat "$dir/slurmctld.pid" 2>/dev/null || true)
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    echo "slurm-local: $dir holds a running cluster (slurmctld pid $pid): stop it first" >&2
    exit 2
  fi
  # A stopped cluster's files: a new cluster starts clean.
  rm -rf "$dir"/{munge,state,spool,log,pmix} "$dir"/{slurm.conf,mpi.conf,slurmctld.pid,slurmd.pid}
  mkdir -p "$dir"/{munge,state,spool,log}
  # munged refuses a key others can read and a socket folder others cannot enter.
  chmod 755 "$dir" "$dir/munge"
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
  local socket=$dir/munge/munge.socket
  # -f: the folder may sit below a world-writable one (/tmp), which munged otherwise refuses.
  munged -f --key-file="$dir/munge/munge.key" --socket="$socket" \
    --log-file="$dir/log/munged.log" --pid-file="$dir/munge/munged.pid" \
    --seed-file="$dir/munge/munged.seed"

  local host user cpus ctld_port slurmd_port first_job
  host=$(hostname -s)
  user=$(id -un)
  cpus=${SLURM_LOCAL_CPUS:-$(nproc)}
  ctld_port=$(free_port)
  slurmd_port=$(free_port)
  [ "$slurmd_port" != "$ctld_port" ] || slurmd_port=$((ctld_port + 1))
  first_job=$((1000 + RANDOM * 2000 + RANDOM % 2000)) # below MaxJobId, 67043328
  cat >"$dir/slurm.conf" <<EOF
# Written by scripts/slurm-local.sh: a single-node cluster in $dir.
ClusterName=local
# Job ids name the PMIx namespace (slurm.pmix.JOB.STEP), from which OpenMPI names its
# shared-memory segments: two local clusters both counting from 1 would mix their jobs' MPI
# messages. A random first id keeps them apart.
FirstJobId=$first_job
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
MpiDefault=none
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
  # srun --mpi=pmix keeps its clients' files in /tmp/spmix_appdir_UID_JOB.STEP by default,
  # which a second local cluster (its jobs numbered from 1 as well) would collide with.
  mkdir -p "$dir/pmix"
  echo "PMIxCliTmpDirBase=$dir/pmix" >"$dir/mpi.conf"
  export SLURM_CONF=$dir/slurm.conf
  # -c / -i: a fresh cluster, no saved state to recover.
  slurmctld -c -i || { logs; stop; exit 1; }
  slurmd -N "$host" || { logs; stop; exit 1; }
  local state=
  for _ in $(seq 100); do
    state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.2
  done
  if [ "$state" != idle ]; then
    echo "slurm-local: node $host is '${state:-not answering}' after 20 s, not idle" >&2
    logs
    stop
    exit 1
  fi
  echo "slurm-local: node $host ($cpus CPUs) is up; export SLURM_CONF=$dir/slurm.conf"
}

# Waits up to $2 tenths of a second for process $1 to end (a zombie has ended: its parent,
# often init, reaps it when it will).
gone() {
  local state
  for _ in $(seq "$2"); do
    state=$(ps -o stat= -p "$1" 2>/dev/null) || return 0
    case $state in Z*) return 0 ;; esac
    sleep 0.1
  done
  return 1
}

# Gives process $1 5 s to end, then SIGTERM, then SIGKILL.
ended() {
  gone "$1" 50 || kill "$1" 2>/dev/null || true
  gone "$1" 50 || kill -9 "$1" 2>/dev/null || true
}

stop() {
  dir=$(cd "$dir" && pwd)
  export SLURM_CONF=$dir/slurm.conf
  # The pids first: a daemon empties its pid file as it shuts down.
  local f pid pids=()
  for f in slurmd.pid slurmctld.pid; do
    pid=$(cat "$dir/$f" 2>/dev/null || true)
    [ -z "$pid" ] || pids+=("$pid")
  done
  if [ ${#pids[@]} -gt 0 ]; then
    scancel --user="$(id -un)" 2>/dev/null || true
    for _ in $(seq 50); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
    # Stops slurmd and slurmctld the orderly way; a signal if that does not answer.
    scontrol shutdown 2>/dev/null || true
  fi
  for pid in "${pids[@]}"; do ended "$pid"; done
  pid=$(cat "$dir/munge/munged.pid" 2>/dev/null || true)
  [ -z "$pid" ] || { kill "$pid" 2>/dev/null || true; ended "$pid"; }
  echo "slurm-local: stopped the cluster in $dir"
}

case $cmd in
  start) start ;;
  stop) stop ;;
  *) usage ;;
esac
